#pragma once
// Checkpoints: the network's weights and buffers, the optimiser's state, and the metadata needed
// to rebuild and resume (network options, training config, epochs done, best validation loss,
// RNG state), in one Torch archive written atomically (temporary file, then rename), behind a
// header with the archive's size and checksum that is verified before Torch reads a byte.
#include <torch/torch.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <limits>
#include <string>

#include "model/network.hpp"

namespace glidr::model {

nlohmann::json to_json(const NetOptions& options);
/// Reads and bounds-checks network options (a checkpoint's, or a config's): every size within
/// what this machine could build, so that a corrupt file is refused before any allocation.
NetOptions net_options_from_json(const nlohmann::json& json, const std::filesystem::path& source);

/// j[key] as an integer in [lo, hi]; throws Error otherwise (a float, a string,
/// out of range: never a narrowing conversion).
long long bounded_int(const nlohmann::json& j, const char* key, long long lo, long long hi);
/// j[key] as a finite number in [lo, hi]; throws Error otherwise.
double bounded_number(const nlohmann::json& j, const char* key, double lo, double hi);

struct CheckpointMeta {
  nlohmann::json config;  // the training config; config["net"] holds the NetOptions
  int epochs_done = 0;
  double best_val = std::numeric_limits<double>::infinity();
  std::string rng_state;  // the trainer's std::mt19937_64, as text
  // Weights for inference only: no optimiser state, and none of the architecture's training-only
  // submodules (its critic). Such a checkpoint cannot be resumed or fine-tuned.
  bool inference_only = false;
};

/// With `discriminator_optimizer`, an adversarial run's second optimiser (MOVES') too.
void save_checkpoint(const std::filesystem::path& path, Generator& model, torch::optim::Optimizer* optimizer,
                     const CheckpointMeta& meta, torch::optim::Optimizer* discriminator_optimizer = nullptr);

/// Reads only the metadata (for building the network before loading it).
CheckpointMeta read_checkpoint_meta(const std::filesystem::path& path);

/// Loads weights (and the optimiser's state when given) into a network built with the
/// checkpoint's own options. Fails with one line naming the file when it is missing, corrupt or
/// truncated, or when `model`'s options differ from the checkpoint's.
CheckpointMeta load_checkpoint(const std::filesystem::path& path, Generator& model, torch::optim::Optimizer* optimizer,
                               torch::optim::Optimizer* discriminator_optimizer = nullptr);

/// Writes what inference needs of the checkpoint `from` to `to` (atomically): the weights without
/// the architecture's training-only submodules, and the metadata, marked inference only. The
/// shipped models of the baselines are such checkpoints.
void export_inference_checkpoint(const std::filesystem::path& from, const std::filesystem::path& to);

/// A network in eval mode built from a checkpoint's options and weights.
Generator load_generator(const std::filesystem::path& path);

}  // namespace glidr::model
