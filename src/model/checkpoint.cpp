#include "model/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace glidr::model {
namespace {

// The file is our envelope around the Torch archive: a 16-byte magic, the archive's size and its
// 64-bit FNV-1a hash (little endian), then the archive. libtorch's unpickler can crash on a
// damaged archive (fuzz_checkpoint found a SIGSEGV in its type parser), so no byte reaches it
// before the size and the hash say the archive is the one we wrote.
constexpr char kMagic[16] = {'G', 'L', 'i', 'D', 'R', '-', 'c', 'h', 'e', 'c', 'k', 'p', 'o', 'i', 'n', 't'};
constexpr std::size_t kHeader = 32;

std::uint64_t fnv1a(const char* bytes, std::size_t size) {
  std::uint64_t hash = 14695981039346656037ull;
  for (std::size_t i = 0; i < size; ++i) hash = (hash ^ std::uint8_t(bytes[i])) * 1099511628211ull;
  return hash;
}

void put_u64(std::string& out, std::uint64_t value) {
  for (int i = 0; i < 8; ++i) out += char((value >> (8 * i)) & 0xFF);
}

std::uint64_t get_u64(const std::string& in, std::size_t at) {
  std::uint64_t value = 0;
  for (int i = 0; i < 8; ++i) value |= std::uint64_t(std::uint8_t(in[at + std::size_t(i)])) << (8 * i);
  return value;
}

torch::serialize::InputArchive open_archive(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail_io(path, "no such checkpoint");
  const std::string file = read_file(path);
  if (file.size() < kHeader || file.compare(0, sizeof kMagic, kMagic, sizeof kMagic) != 0) {
    fail(path, "not a glidr checkpoint (no GLiDR-checkpoint header)");
  }
  const std::uint64_t size = get_u64(file, 16), hash = get_u64(file, 24);
  if (size != file.size() - kHeader) {
    fail(path, "truncated checkpoint: the header promises " + std::to_string(size) + " bytes, the file holds " +
                   std::to_string(file.size() - kHeader));
  }
  if (fnv1a(file.data() + kHeader, file.size() - kHeader) != hash) fail(path, "corrupt checkpoint (checksum mismatch)");
  torch::serialize::InputArchive archive;
  try {
    std::istringstream bytes(file.substr(kHeader));
    archive.load_from(bytes);
  } catch (const std::exception&) {
    fail(path, "corrupt checkpoint (not a readable Torch archive)");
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
    meta.best_val =
        json.at("best_val").is_null() ? std::numeric_limits<double>::infinity() : json.at("best_val").get<double>();
    meta.rng_state = json.at("rng_state").get<std::string>();
    meta.inference_only = json.value("inference_only", false);
  } catch (const std::exception& e) {
    fail(path, std::string("checkpoint has no valid metadata (") + e.what() + ")");
  }
  return meta;
}

/// `value` (named `key` in messages) as an integer in [lo, hi].
long long int_in_range(const nlohmann::json& value, const char* key, long long lo, long long hi) {
  if (!value.is_number_integer() ||
      (value.is_number_unsigned() && value.get<unsigned long long>() > (unsigned long long)hi) ||
      value.get<long long>() < lo || value.get<long long>() > hi) {
    throw Error(std::string(key) + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return value.get<long long>();
}

bool is_training_only(const std::string& child, const std::vector<std::string>& training_only) {
  return std::find(training_only.begin(), training_only.end(), child) != training_only.end();
}

/// torch::nn::Module::save without the network's training-only children.
void save_inference_weights(torch::serialize::OutputArchive& archive, const Network& network) {
  const torch::nn::Module& module = *network.module();
  for (const auto& p : module.named_parameters(/*recurse=*/false)) archive.write(p.key(), p.value());
  for (const auto& b : module.named_buffers(/*recurse=*/false)) archive.write(b.key(), b.value(), /*is_buffer=*/true);
  const auto training_only = network.training_only_modules();
  for (const auto& child : module.named_children()) {
    if (is_training_only(child.key(), training_only)) continue;
    torch::serialize::OutputArchive sub;
    child.value()->save(sub);
    archive.write(child.key(), sub);
  }
}

/// torch::nn::Module::load of what save_inference_weights wrote. The root's own parameters and
/// buffers come first (a stage, which says what is training-only); the training-only children
/// keep their initial weights.
void load_inference_weights(torch::serialize::InputArchive& archive, Network& network) {
  torch::NoGradGuard no_grad;
  torch::nn::Module& module = *network.module();
  for (auto& p : module.named_parameters(/*recurse=*/false)) archive.read(p.key(), p.value());
  for (auto& b : module.named_buffers(/*recurse=*/false)) archive.read(b.key(), b.value(), /*is_buffer=*/true);
  const auto training_only = network.training_only_modules();
  for (const auto& child : module.named_children()) {
    if (is_training_only(child.key(), training_only)) continue;
    torch::serialize::InputArchive sub;
    archive.read(child.key(), sub);
    child.value()->load(sub);
  }
}

/// Loads the weights (and the optimiser's state when given) of an opened checkpoint into
/// `model`, which must have the checkpoint's own network options.
void load_state(torch::serialize::InputArchive& archive, const CheckpointMeta& meta, const std::filesystem::path& path,
                Generator& model, torch::optim::Optimizer* optimizer,
                torch::optim::Optimizer* discriminator_optimizer) {
  const NetOptions saved = net_options_from_json(meta.config.at("net"), path);
  if (to_json(saved) != to_json(model.options())) {
    fail(path, "checkpoint network " + to_json(saved).dump() + " differs from the requested " +
                   to_json(model.options()).dump());
  }
  if (meta.inference_only && (optimizer || discriminator_optimizer))
    fail(path, "is an inference checkpoint (no optimiser state, no critic): resume from the run's last.pt");
  try {
    torch::serialize::InputArchive weights;
    archive.read("model", weights);
    if (meta.inference_only) {
      load_inference_weights(weights, model.network());
    } else {
      model.module()->load(weights);
    }
    if (optimizer) {
      torch::serialize::InputArchive optimiser_state;
      archive.read("optimizer", optimiser_state);
      optimizer->load(optimiser_state);
    }
    if (discriminator_optimizer) {
      torch::serialize::InputArchive state;
      archive.read("discriminator_optimizer", state);
      discriminator_optimizer->load(state);
    }
  } catch (const std::exception& e) {
    std::string what = e.what();
    what = what.substr(0, what.find('\n'));
    fail(path, "checkpoint does not fit the network (" + what + ")");
  }
}

}  // namespace

nlohmann::json to_json(const NetOptions& o) {
  return {{"arch", o.arch},         {"widths", o.widths},           {"decoder", o.decoder}, {"k", o.k},
          {"residual", o.residual}, {"return_head", o.return_head}, {"height", o.height},   {"width", o.width},
          {"scale", o.scale},       {"coordinates", o.coordinates}, {"input", o.input}};
}

long long bounded_int(const nlohmann::json& j, const char* key, long long lo, long long hi) {
  return int_in_range(j.at(key), key, lo, hi);
}

double bounded_number(const nlohmann::json& j, const char* key, double lo, double hi) {
  const auto& value = j.at(key);
  if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() < lo ||
      value.get<double>() > hi) {
    throw Error(std::string(key) + " must be a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return value.get<double>();
}

NetOptions net_options_from_json(const nlohmann::json& j, const std::filesystem::path& source) {
  constexpr int kMaxWidth = 4096;
  NetOptions o;
  try {
    o.arch = j.at("arch").get<std::string>();
    const auto& known = architectures();
    if (std::none_of(known.begin(), known.end(), [&](const Architecture& a) { return o.arch == a.name; }))
      throw Error("arch must be one of " + architecture_names());
    auto widths = [&](const char* key, std::size_t lo, std::size_t hi) {
      const auto& list = j.at(key);
      if (!list.is_array() || list.size() < lo || list.size() > hi)
        throw Error(std::string(key) + " has the wrong length");
      std::vector<int> out;
      for (const auto& width : list) out.push_back(int(int_in_range(width, key, 1, kMaxWidth)));
      return out;
    };
    o.widths = widths("widths", 4, 4);
    o.decoder = widths("decoder", 0, 8);
    o.k = int(bounded_int(j, "k", 1, 256));
    o.residual = j.at("residual").get<bool>();
    o.return_head = j.value("return_head", false);  // checkpoints before the return head have none
    o.height = int(bounded_int(j, "height", 1, 1024));
    o.width = int(bounded_int(j, "width", 1, 8192));
    if (o.height * o.width > (1 << 20)) throw Error("height x width is more than 2^20 nodes");
    o.scale = float(bounded_number(j, "scale", 1e-3, 1e6));
    o.coordinates = j.value("coordinates", "xyz");  // checkpoints before polar outputs wrote x, y, z
    if (o.coordinates != "xyz" && o.coordinates != "polar") throw Error("coordinates must be xyz or polar");
    o.input = j.value("input", "xyz");  // checkpoints before filled-polar inputs read x, y, z
    if (o.input != "xyz" && o.input != "filled-polar") throw Error("input must be xyz or filled-polar");
  } catch (const std::exception& e) {
    fail(source, std::string("bad network options (") + e.what() + ")");
  }
  return o;
}

namespace {

/// Writes `archive` (weights, optimiser states) with `meta` behind the checked header, atomically.
void write_checkpoint(const std::filesystem::path& path, torch::serialize::OutputArchive& archive,
                      const CheckpointMeta& meta) {
  nlohmann::json json = {
      {"config", meta.config},
      {"epochs_done", meta.epochs_done},
      {"best_val", std::isfinite(meta.best_val) ? nlohmann::json(meta.best_val) : nlohmann::json(nullptr)},
      {"rng_state", meta.rng_state}};
  if (meta.inference_only) json["inference_only"] = true;
  archive.write("meta", c10::IValue(json.dump()));
  std::ostringstream bytes;
  archive.save_to(bytes);
  const std::string payload = bytes.str();
  std::string file(kMagic, sizeof kMagic);
  put_u64(file, payload.size());
  put_u64(file, fnv1a(payload.data(), payload.size()));
  write_text_atomically(path, file + payload);
}

}  // namespace

void save_checkpoint(const std::filesystem::path& path, Generator& model, torch::optim::Optimizer* optimizer,
                     const CheckpointMeta& meta, torch::optim::Optimizer* discriminator_optimizer) {
  torch::serialize::OutputArchive archive, weights, optimiser_state;
  model.module()->save(weights);
  archive.write("model", weights);
  if (optimizer) {
    optimizer->save(optimiser_state);
    archive.write("optimizer", optimiser_state);
  }
  if (discriminator_optimizer) {
    torch::serialize::OutputArchive state;
    discriminator_optimizer->save(state);
    archive.write("discriminator_optimizer", state);
  }
  write_checkpoint(path, archive, meta);
}

void export_inference_checkpoint(const std::filesystem::path& from, const std::filesystem::path& to) {
  auto source = open_archive(from);  // read and verified once
  CheckpointMeta meta = read_meta(source, from);
  Generator model(net_options_from_json(meta.config.at("net"), from));
  load_state(source, meta, from, model, nullptr, nullptr);
  meta.inference_only = true;
  torch::serialize::OutputArchive archive, weights;
  save_inference_weights(weights, model.network());
  archive.write("model", weights);
  write_checkpoint(to, archive, meta);
}

CheckpointMeta read_checkpoint_meta(const std::filesystem::path& path) {
  auto archive = open_archive(path);
  return read_meta(archive, path);
}

CheckpointMeta load_checkpoint(const std::filesystem::path& path, Generator& model, torch::optim::Optimizer* optimizer,
                               torch::optim::Optimizer* discriminator_optimizer) {
  auto archive = open_archive(path);
  const CheckpointMeta meta = read_meta(archive, path);
  load_state(archive, meta, path, model, optimizer, discriminator_optimizer);
  return meta;
}

Generator load_generator(const std::filesystem::path& path) {
  auto archive = open_archive(path);  // read and verified once
  const CheckpointMeta meta = read_meta(archive, path);
  Generator model(net_options_from_json(meta.config.at("net"), path));
  load_state(archive, meta, path, model, nullptr, nullptr);
  model.module()->eval();
  return model;
}

}  // namespace glidr::model
