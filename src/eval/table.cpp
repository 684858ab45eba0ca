// The evaluation's JSON and its Table-1-style Markdown.
#include <cstdio>
#include <set>

#include "eval/evaluate.hpp"

namespace glidr::eval {
namespace {

/// Settings in the paper's column order (dense, sparse), then any others.
std::vector<std::string> ordered_settings(const EvalResult& result) {
  std::vector<std::string> settings;
  for (const char* s : {"dense", "sparse"})
    if (result.count(s)) settings.push_back(s);
  for (const auto& [s, methods] : result)
    if (s != "dense" && s != "sparse") settings.push_back(s);
  return settings;
}

/// identity first, then the models in the order given, then target.
std::vector<std::string> ordered_methods(const EvalOptions& options) {
  std::vector<std::string> names = {"identity"};
  for (const auto& m : options.models) names.push_back(m.name);
  if (options.with_target) names.push_back("target");
  return names;
}

std::string format(double v) {
  char text[32];
  std::snprintf(text, sizeof text, std::abs(v) >= 1000 ? "%.1f" : std::abs(v) >= 1 ? "%.3f" : "%.4g", v);
  return text;
}

}  // namespace

nlohmann::json to_json(const EvalResult& result, const EvalOptions& options) {
  nlohmann::json j = {{"variant", metrics::variant_name(options.metrics.variant)},
                      {"data", options.split_dir.string()},
                      {"units", "metres"},
                      {"emd", options.metrics.with_emd},
                      {"tau_m", options.mask.tau}};
  for (const auto& [setting, methods] : result) {
    nlohmann::json block;
    for (const auto& [name, r] : methods) {
      block[name] = {{"frames", r.frames},
                     {"cd", r.values.cd},
                     {"emd", options.metrics.with_emd ? nlohmann::json(r.values.emd) : nlohmann::json(nullptr)},
                     {"jsd", r.values.jsd},
                     {"mmd", r.values.mmd},
                     {"rmse", r.values.rmse},
                     {"mask_precision", r.mask.precision()},
                     {"mask_recall", r.mask.recall()},
                     {"mask_iou", r.mask.iou()},
                     {"infer_ms", r.infer_ms}};
      if (options.per_scan) {
        nlohmann::json scans = nlohmann::json::array();
        for (std::size_t k = 0; k < r.mask_per_scan.size(); ++k) {
          const auto& q = r.mask_per_scan[k];
          nlohmann::json scan = {
              {"mask_tp", q.true_positive}, {"mask_fp", q.false_positive}, {"mask_fn", q.false_negative}};
          if (k < r.per_scan.size()) {
            const auto& v = r.per_scan[k];
            scan.update({{"cd", v.cd}, {"emd", v.emd}, {"jsd", v.jsd}, {"mmd", v.mmd}, {"rmse", v.rmse}});
          }
          scans.push_back(scan);
        }
        block[name]["per_scan"] = scans;
      }
    }
    j[setting] = {{"methods", block}};
  }
  return j;
}

std::string to_markdown(const EvalResult& result, const EvalOptions& options) {
  const auto settings = ordered_settings(result);
  const auto names = ordered_methods(options);
  struct Column {
    const char* title;
    double metrics::MetricValues::*field;
  };
  std::vector<Column> columns = {{"CD", &metrics::MetricValues::cd},
                                 {"JSD", &metrics::MetricValues::jsd},
                                 {"MMD", &metrics::MetricValues::mmd},
                                 {"RMSE", &metrics::MetricValues::rmse}};
  if (options.metrics.with_emd) columns.push_back({"EMD", &metrics::MetricValues::emd});
  std::string md = "| Method |";
  std::string rule = "|---|";
  for (const auto& c : columns) {
    for (const auto& s : settings) {
      md += std::string(" ") + c.title + " " + s + " |";
      rule += "---|";
    }
  }
  md += "\n" + rule + "\n";
  for (const auto& name : names) {
    md += "| " + name + " |";
    for (const auto& c : columns) {
      for (const auto& s : settings) {
        const auto& methods = result.at(s);
        const auto it = methods.find(name);
        md += " " + (it == methods.end() ? std::string("-") : format(it->second.values.*c.field)) + " |";
      }
    }
    md += "\n";
  }
  md += "\n| Method | Setting | Mask precision | Mask recall | Mask IoU |\n|---|---|---|---|---|\n";
  for (const auto& name : names) {
    for (const auto& s : settings) {
      const auto& methods = result.at(s);
      const auto it = methods.find(name);
      if (it == methods.end()) continue;
      const auto& q = it->second.mask;
      md += "| " + name + " | " + s + " | " + format(q.precision()) + " | " + format(q.recall()) + " | " +
            format(q.iou()) + " |\n";
    }
  }
  return md;
}

}  // namespace glidr::eval
