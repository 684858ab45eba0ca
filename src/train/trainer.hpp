#pragma once
// `glidr train`: Adam with weight decay and cosine annealing, validation every epoch, atomic
// checkpoints (every epoch and the best), resumable with identical results.
//
// Run folder: config.json, losses.csv (one row per epoch), losses.png, last.pt, best.pt.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "model/glidr_net.hpp"
#include "model/loss.hpp"

namespace glidr::train {

struct TrainConfig {
  std::filesystem::path data, out;
  int epochs = 20;
  int batch = 8;
  double lr = 1e-3, weight_decay = 1e-4, min_lr = 1e-5;
  std::int64_t max_train_frames = 0, max_val_frames = 0;  // 0: all
  int threads = 0;                                        // 0: all cores
  std::uint64_t seed = 0;
  model::NetOptions net;  // net.height/width are the --beams/--width of the input
  model::LossOptions loss;

  nlohmann::json to_json() const;
  static TrainConfig from_json(const nlohmann::json& json, const std::filesystem::path& source);
};

struct EpochRecord {
  int epoch = 0;
  double lr = 0, seconds = 0, scans_per_s = 0;
  double train_total = 0, train_l1 = 0, train_topo_out = 0, train_topo_128 = 0, train_topo_512 = 0;
  double val_total = 0, val_l1 = 0, val_topo_out = 0, val_topo_128 = 0, val_topo_512 = 0;
};

struct TrainResult {
  std::vector<EpochRecord> history;
  double best_val = 0;
  int best_epoch = 0;
};

/// Trains per `config` into config.out. With `resume`, continues the run in config.out from its
/// last.pt (the saved config wins, except epochs and threads). Without it, fails if config.out
/// already holds a run. Stops with a one-line error on a non-finite loss, keeping the last good
/// checkpoint. Progress on stderr.
TrainResult train(TrainConfig config, bool resume);

/// The cosine-annealed learning rate of `epoch` (0-based) of `epochs`.
double cosine_lr(double lr, double min_lr, int epoch, int epochs);

}  // namespace glidr::train
