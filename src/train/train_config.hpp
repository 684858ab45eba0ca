#pragma once
// What a training run is: its configuration (config.json, and every checkpoint's metadata) and
// its history, one record per epoch (losses.csv, and the checkpoints).
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "model/loss.hpp"
#include "model/net_io.hpp"

namespace glidr::train {

struct TrainOptions {
  std::filesystem::path data, out;
  /// The recipe the options came from (train/recipe.hpp: a shipped recipe's name or a file), or empty.
  std::string recipe;
  int epochs = 20;
  int batch = 8;
  double lr = 1e-3, weight_decay = 1e-4, min_lr = 1e-5;
  std::int64_t max_train_frames = 0, max_val_frames = 0;  // 0: all
  int threads = 0;                                        // 0: all cores
  std::uint64_t seed = 0;
  /// Training frames (spread over the set) of the BatchNorm calibration before each validation and
  /// checkpoint (0: none).
  std::int64_t bn_calibration = 0;
  /// > 0: the topology weights were set at initialisation so that each term's gradient is this
  /// fraction of L1's (the computed weights are in `loss`).
  double lambda_auto = 0;
  /// --static-clutter: synthetic static structures per training frame on average
  /// (train/clutter.hpp; 0: none).
  double static_clutter = 0;
  double clutter_poles = 0.5;  // --clutter-poles: the share of poles among them (the rest bushes)
  /// --init: the checkpoint whose weights the run starts from (a fine-tune; empty: a fresh network).
  std::filesystem::path init;
  /// An architecture of stages (model/network.hpp; dslr's three): the epochs of each, summing to `epochs`.
  std::vector<int> stage_epochs;
  /// The ranks that trained it (the latest session's, for a resumed run): --batch is their sum.
  int world_size = 1;
  model::NetOptions net;  // net.height/width are the --beams/--width of the input
  model::LossOptions loss;

  nlohmann::json to_json() const;
  /// The training stage (1, 2, ...) of `epoch` (0-based) by stage_epochs; 0 without stages.
  int stage_of(int epoch) const;
  /// Bounds-checked; fails with one line naming `source`. Configs from before the topology
  /// variants (a boolean "topology") read as `paper` or `none`, without calibration.
  static TrainOptions from_json(const nlohmann::json& json, const std::filesystem::path& source);
};

/// The loss terms of a pass, means over its batches (each unweighted but the total).
struct LossMeans {
  double total = 0, l1 = 0, topo_out = 0, topo_128 = 0, topo_512 = 0, return_bce = 0;
  double adversarial = 0;                     // DSLR's discriminator terms
  double topo_latent = 0;                     // TopoAE's signature loss
  double contrastive = 0, discriminator = 0;  // MOVES' triplet term and discriminator loss

  /// Every term, by its losses.csv name (after train_ / val_), in column order.
  using Term = double LossMeans::*;
  static const std::vector<std::pair<const char*, Term>>& terms();
};

struct EpochRecord {
  int epoch = 0;
  double lr = 0, seconds = 0, scans_per_s = 0;
  LossMeans train, val;

  nlohmann::json to_json() const;
  /// Fields missing from older histories read as 0.
  static EpochRecord from_json(const nlohmann::json& json);
};

/// losses.csv: a header, then one row per epoch.
std::string history_csv(const std::vector<EpochRecord>& history);

}  // namespace glidr::train
