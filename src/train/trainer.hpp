#pragma once
// `glidr train`, for any registered network (model/network.hpp), which gives its loss, its
// training stages and each stage's optimisers (GLiDR's: Adam with weight decay, not on
// BatchNorm's scale and shift, and cosine annealing); optionally (--bn-calibration) BatchNorm's
// running statistics recomputed over training frames before each validation; validation every
// epoch; atomic checkpoints (every epoch, and the best by validation L1); resumable with
// identical results.
//
// Run folder: config.json, losses.csv (one row per epoch), losses.png, last.pt, best.pt.
#include <filesystem>
#include <memory>
#include <vector>

#include "model/collective.hpp"
#include "model/network.hpp"
#include "train/train_config.hpp"

namespace glidr::train {

struct TrainResult {
  std::vector<EpochRecord> history;
  double best_val_l1 = 0;
  int best_epoch = 0;
  /// Distributed: the mean time of one step's gradient all-reduce in this session (ms); else 0.
  double allreduce_ms = 0;
};

/// Trains per `config` into config.out. With `resume`, continues the run in config.out from its
/// last.pt (the saved config wins, except threads and epochs when config.epochs > 0). Without it, fails if config.out
/// already holds a run. Stops with a one-line error on a non-finite loss, keeping the last good
/// checkpoint. Progress on stderr.
///
/// With a distributed `group` (train/distributed.hpp), this process is one rank of a data-parallel
/// run that trains the model one process would at the same global config.batch (which the world
/// size must divide): every rank runs its part of each global batch (train/batches.hpp), BatchNorm
/// takes its statistics over all parts, the loss is normalised by the whole batch and the
/// gradients are summed over the ranks before every rank takes the same Adam step. Rank 0 alone
/// writes the run folder; after each epoch the ranks check that their weights and data order
/// still agree.
TrainResult train(TrainOptions config, bool resume, const std::shared_ptr<const model::Collective>& group = nullptr);

/// The cosine-annealed learning rate of `epoch` (0-based) of `epochs`.
double cosine_lr(double lr, double min_lr, int epoch, int epochs);

/// --lambda-auto: each active topology weight of `loss` (lambda > 0; TopoAE's lambda_latent too) set to
/// fraction * |grad L1| / |grad T| over the network's parameters on one batch, at the current
/// weights. BatchNorm's running statistics are left as they were.
void auto_lambdas(model::Generator& net, const torch::Tensor& input, const model::LossTarget& target,
                  model::LossOptions& loss, double fraction);

}  // namespace glidr::train
