#include "model/checkpoint.hpp"

#include <sstream>

#include "data/atomic_file.hpp"
#include "data/error.hpp"

namespace glidr::model {
namespace {

torch::serialize::InputArchive open_archive(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "no such checkpoint");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path.string());
  } catch (const std::exception&) {
    fail(path, "corrupt or truncated checkpoint (not a readable Torch archive)");
  }
  return archive;
}

CheckpointMeta read_meta(torch::serialize::InputArchive& archive, const std::filesystem::path& path) {
  c10::IValue value;
  CheckpointMeta meta;
  try {
    archive.read("meta", value);
    const auto json = nlohmann::json::parse(value.toStringRef());
    meta.config = json.at("config");
    meta.epochs_done = json.at("epochs_done").get<int>();
    meta.best_val = json.at("best_val").is_null() ? std::numeric_limits<double>::infinity() : json.at("best_val").get<double>();
    meta.rng_state = json.at("rng_state").get<std::string>();
  } catch (const std::exception& e) {
    fail(path, std::string("checkpoint has no valid metadata (") + e.what() + ")");
  }
  return meta;
}

}  // namespace

nlohmann::json to_json(const NetOptions& o) {
  return {{"arch", o.arch}, {"widths", o.widths}, {"decoder", o.decoder}, {"k", o.k},
          {"residual", o.residual}, {"height", o.height}, {"width", o.width}, {"scale", o.scale}};
}

NetOptions net_options_from_json(const nlohmann::json& j, const std::filesystem::path& source) {
  NetOptions o;
  try {
    o.arch = j.at("arch").get<std::string>();
    o.widths = j.at("widths").get<std::vector<int>>();
    o.decoder = j.at("decoder").get<std::vector<int>>();
    o.k = j.at("k").get<int>();
    o.residual = j.at("residual").get<bool>();
    o.height = j.at("height").get<int>();
    o.width = j.at("width").get<int>();
    o.scale = j.at("scale").get<float>();
  } catch (const std::exception& e) {
    fail(source, std::string("bad network options (") + e.what() + ")");
  }
  return o;
}

void save_checkpoint(const std::filesystem::path& path, Generator& model, torch::optim::Optimizer* optimizer,
                     const CheckpointMeta& meta) {
  torch::serialize::OutputArchive archive, weights, optimiser_state;
  model.module()->save(weights);
  archive.write("model", weights);
  if (optimizer) {
    optimizer->save(optimiser_state);
    archive.write("optimizer", optimiser_state);
  }
  const nlohmann::json json = {{"config", meta.config},
                               {"epochs_done", meta.epochs_done},
                               {"best_val", std::isfinite(meta.best_val) ? nlohmann::json(meta.best_val) : nlohmann::json(nullptr)},
                               {"rng_state", meta.rng_state}};
  archive.write("meta", c10::IValue(json.dump()));
  std::ostringstream bytes;
  archive.save_to(bytes);
  write_text_atomically(path, bytes.str());
}

CheckpointMeta read_checkpoint_meta(const std::filesystem::path& path) {
  auto archive = open_archive(path);
  return read_meta(archive, path);
}

CheckpointMeta load_checkpoint(const std::filesystem::path& path, Generator& model, torch::optim::Optimizer* optimizer) {
  auto archive = open_archive(path);
  CheckpointMeta meta = read_meta(archive, path);
  const NetOptions saved = net_options_from_json(meta.config.at("net"), path);
  if (to_json(saved) != to_json(model.options())) {
    fail(path, "checkpoint network " + to_json(saved).dump() + " differs from the requested " + to_json(model.options()).dump());
  }
  try {
    torch::serialize::InputArchive weights;
    archive.read("model", weights);
    model.module()->load(weights);
    if (optimizer) {
      torch::serialize::InputArchive optimiser_state;
      archive.read("optimizer", optimiser_state);
      optimizer->load(optimiser_state);
    }
  } catch (const std::exception& e) {
    std::string what = e.what();
    what = what.substr(0, what.find('\n'));
    fail(path, "checkpoint does not fit the network (" + what + ")");
  }
  return meta;
}

Generator load_generator(const std::filesystem::path& path) {
  const CheckpointMeta meta = read_checkpoint_meta(path);
  Generator model(net_options_from_json(meta.config.at("net"), path));
  load_checkpoint(path, model, nullptr);
  model.module()->eval();
  return model;
}

}  // namespace glidr::model
