// glidr eval: the paper's Table 1 on data we can all run: every model and the identity baseline
// on a paired split, CD / JSD / MMD / RMSE / EMD per setting, and the quality of the mask.
#include <cmath>
#include <iostream>

#include "augment/default_model.hpp"
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "eval/evaluate.hpp"

namespace glidr::cli {

void register_eval(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval", "Evaluate models and the identity baseline on a paired split (Table 1 metrics, mask quality)");
  struct Flags {
    std::string data, split = "test", models, variant = "paper", json;
    bool no_emd = false;
  };
  auto flags = std::make_shared<Flags>();
  auto options = std::make_shared<eval::EvalOptions>();
  cmd->add_option("--data", flags->data,
                  "Pair data: a simulator output (pairs/SPLIT/), a folder with SPLIT/, or a pair set")
      ->required();
  cmd->add_option("--split", flags->split, "Split to evaluate")->capture_default_str();
  cmd->add_option(
      "--models", flags->models,
      "NAME=CHECKPOINT[,NAME=CHECKPOINT...] (a checkpoint or an ensemble manifest; identity is always added; "
      "default: default=the default model, see augment --help)");
  cmd->add_option("--variant", flags->variant, "Metric definitions: paper or authors-code")->capture_default_str();
  cmd->add_option("--json", flags->json, "Also write the results as JSON to this file");
  cmd->add_option("--max-frames", options->max_frames, "Only the first N frames (0: all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--tau", options->mask.tau, "Mask threshold, metres along the ray")->capture_default_str();
  cmd->add_option("--threads", options->threads, "Threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--no-emd", flags->no_emd, "Skip EMD (the slow metric)");
  cmd->add_flag("--with-target", options->with_target,
                "Add the static target as a method: the best mask from a perfect output");
  cmd->add_flag("--per-scan", options->per_scan,
                "The JSON also holds every scan's metrics and mask counts (for paired bootstraps)");
  cmd->callback([=] {
    eval::EvalOptions o = *options;
    if (!flags->json.empty()) check_output_target(flags->json);
    try {
      o.metrics.variant = metrics::parse_variant(flags->variant);
      o.models = eval::parse_model_list(flags->models);
    } catch (const Error& e) {
      throw CLI::ValidationError(e.what());
    }
    if (o.models.empty()) o.models.push_back({"default", augment::default_model()});
    if (!(std::isfinite(o.mask.tau) && o.mask.tau > 0))
      throw CLI::ValidationError("--tau", "must be a finite number > 0");
    o.metrics.with_emd = !flags->no_emd;
    const std::filesystem::path data = flags->data;
    std::error_code ec;
    if (std::filesystem::is_directory(data / "pairs" / flags->split, ec)) {
      o.split_dir = data / "pairs" / flags->split;
    } else if (std::filesystem::is_directory(data / flags->split, ec)) {
      o.split_dir = data / flags->split;
    } else {
      o.split_dir = data;
    }
    const auto result = eval::evaluate(o);
    if (!flags->json.empty()) write_text_atomically(flags->json, eval::to_json(result, o).dump(2) + "\n");
    std::cout << "Metrics (" << metrics::variant_name(o.metrics.variant) << " definitions, metres) on "
              << o.split_dir.string() << "\n\n"
              << eval::to_markdown(result, o);
  });
}

}  // namespace glidr::cli
