#include "train/train_config.hpp"

#include <functional>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "model/checkpoint.hpp"

namespace glidr::train {
namespace {

using nlohmann::json;

/// The record's numbers by column name, in the order of losses.csv.
using Field = std::function<double&(EpochRecord&)>;
const std::vector<std::pair<std::string, Field>>& record_fields() {
  static const std::vector<std::pair<std::string, Field>> fields = [] {
    std::vector<std::pair<std::string, Field>> f = {
        {"lr", [](EpochRecord& r) -> double& { return r.lr; }},
        {"seconds", [](EpochRecord& r) -> double& { return r.seconds; }},
        {"scans_per_s", [](EpochRecord& r) -> double& { return r.scans_per_s; }},
    };
    for (auto pass : {&EpochRecord::train, &EpochRecord::val})
      for (const auto& [name, term] : LossMeans::terms())
        f.push_back({std::string(pass == &EpochRecord::train ? "train_" : "val_") + name,
                     [pass, term = term](EpochRecord& r) -> double& { return (r.*pass).*term; }});
    return f;
  }();
  return fields;
}

}  // namespace

const std::vector<std::pair<const char*, LossMeans::Term>>& LossMeans::terms() {
  static const std::vector<std::pair<const char*, Term>> list = {{"total", &LossMeans::total},
                                                                 {"l1", &LossMeans::l1},
                                                                 {"topo_out", &LossMeans::topo_out},
                                                                 {"topo_128", &LossMeans::topo_128},
                                                                 {"topo_512", &LossMeans::topo_512},
                                                                 {"return", &LossMeans::return_bce},
                                                                 {"adversarial", &LossMeans::adversarial},
                                                                 {"topo_latent", &LossMeans::topo_latent},
                                                                 {"contrastive", &LossMeans::contrastive},
                                                                 {"discriminator", &LossMeans::discriminator}};
  return list;
}

json EpochRecord::to_json() const {
  json j = {{"epoch", epoch}};
  EpochRecord copy = *this;
  for (const auto& [name, field] : record_fields()) j[name] = field(copy);
  return j;
}

EpochRecord EpochRecord::from_json(const json& j) {
  EpochRecord r;
  r.epoch = j.at("epoch");
  for (const auto& [name, field] : record_fields()) field(r) = j.value(name, 0.0);
  return r;
}

std::string history_csv(const std::vector<EpochRecord>& history) {
  std::ostringstream csv;
  csv << "epoch";
  for (const auto& [name, field] : record_fields()) csv << ',' << name;
  csv << '\n';
  for (EpochRecord r : history) {
    csv << r.epoch;
    for (const auto& [name, field] : record_fields()) csv << ',' << field(r);
    csv << '\n';
  }
  return csv.str();
}

json TrainOptions::to_json() const {
  return {{"data", data.string()},
          {"recipe", recipe},
          {"epochs", epochs},
          {"batch", batch},
          {"lr", lr},
          {"weight_decay", weight_decay},
          {"min_lr", min_lr},
          {"max_train_frames", max_train_frames},
          {"max_val_frames", max_val_frames},
          {"seed", seed},
          {"bn_calibration", bn_calibration},
          {"lambda_auto", lambda_auto},
          {"static_clutter", static_clutter},
          {"clutter_poles", clutter_poles},
          {"init", init.string()},
          {"world_size", world_size},
          {"stage_epochs", stage_epochs},
          {"net", model::to_json(net)},
          {"loss",
           {{"topology", model::topology_name(loss.topology)},
            {"lambda_out", loss.lambda_out},
            {"lambda_128", loss.lambda_128},
            {"lambda_512", loss.lambda_512},
            {"lambda_return", loss.lambda_return},
            {"lambda_latent", loss.lambda_latent},
            {"adversarial_scale", loss.adversarial_scale},
            {"norm", model::loss_norm_name(loss.norm)}}}};
}

int TrainOptions::stage_of(int epoch) const {
  if (stage_epochs.empty()) return 0;
  int end = 0;
  for (int s = 0; s < int(stage_epochs.size()); ++s)
    if (epoch < (end += stage_epochs[std::size_t(s)])) return s + 1;
  return int(stage_epochs.size());
}

TrainOptions TrainOptions::from_json(const json& j, const std::filesystem::path& source) {
  TrainOptions c;
  try {
    using model::bounded_int;
    using model::bounded_number;
    c.data = j.at("data").get<std::string>();
    c.recipe = j.contains("recipe") ? j.at("recipe").get<std::string>() : "";
    c.epochs = int(bounded_int(j, "epochs", 0, 1 << 20));
    c.batch = int(bounded_int(j, "batch", 1, 1 << 16));
    c.lr = bounded_number(j, "lr", 0, 1e3);
    c.weight_decay = bounded_number(j, "weight_decay", 0, 1e3);
    c.min_lr = bounded_number(j, "min_lr", 0, 1e3);
    c.max_train_frames = decltype(c.max_train_frames)(bounded_int(j, "max_train_frames", 0, 1LL << 40));
    c.max_val_frames = decltype(c.max_val_frames)(bounded_int(j, "max_val_frames", 0, 1LL << 40));
    c.seed = decltype(c.seed)(bounded_int(j, "seed", 0, std::numeric_limits<long long>::max()));
    c.bn_calibration = j.contains("bn_calibration") ? bounded_int(j, "bn_calibration", 0, 1LL << 40) : 0;
    c.lambda_auto = j.contains("lambda_auto") ? bounded_number(j, "lambda_auto", 0, 1e6) : 0;
    c.static_clutter = j.contains("static_clutter") ? bounded_number(j, "static_clutter", 0, 1000) : 0;
    c.clutter_poles = j.contains("clutter_poles") ? bounded_number(j, "clutter_poles", 0, 1) : 0.5;
    c.init = j.contains("init") ? j.at("init").get<std::string>() : "";
    c.world_size = j.contains("world_size") ? int(bounded_int(j, "world_size", 1, 4096)) : 1;
    if (j.contains("stage_epochs")) {
      const auto& stages = j.at("stage_epochs");
      if (!stages.is_array() || stages.size() > 16) throw Error("stage_epochs must list at most 16 stages");
      for (std::size_t i = 0; i < stages.size(); ++i) {
        const nlohmann::json one = {{"stage_epochs", stages[i]}};
        c.stage_epochs.push_back(int(bounded_int(one, "stage_epochs", 1, 1 << 20)));
      }
    }
    const auto& l = j.at("loss");
    const auto& topology = l.at("topology");
    if (topology.is_boolean())
      c.loss.topology = topology.get<bool>() ? model::Topology::Paper : model::Topology::None;
    else
      c.loss.topology = model::parse_topology(topology.get<std::string>());
    c.loss.lambda_out = bounded_number(l, "lambda_out", 0, 1e6);
    c.loss.lambda_128 = bounded_number(l, "lambda_128", 0, 1e6);
    c.loss.lambda_512 = bounded_number(l, "lambda_512", 0, 1e6);
    c.loss.lambda_return = l.contains("lambda_return") ? bounded_number(l, "lambda_return", 0, 1e6) : 1.0;
    c.loss.lambda_latent = l.contains("lambda_latent") ? bounded_number(l, "lambda_latent", 0, 1e6) : 1.0;
    c.loss.adversarial_scale = l.contains("adversarial_scale") ? bounded_number(l, "adversarial_scale", 0, 1e6) : 1.0;
    c.loss.norm = model::parse_loss_norm(l.at("norm").get<std::string>());
    if (!j.contains("net")) throw Error("no network options");
  } catch (const std::exception& e) {
    fail(source, std::string("bad training config (") + e.what() + ")");
  }
  c.net = model::net_options_from_json(j.at("net"), source);  // names `source` in its own errors
  return c;
}

}  // namespace glidr::train
