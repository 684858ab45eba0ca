#pragma once
// Batches of a split in memory and the passes over them shared by training and diagnostics:
// the loss of a batch, the BatchNorm calibration and the validation pass. In a training group
// (model/collective.hpp) every batch is global: rank r takes its frames r, r + W, r + 2W, ...
// (as PyTorch's DistributedSampler over the same permutation), so that W ranks at batch B / W
// see exactly the batches of one process at batch B.
#include <torch/torch.h>

#include "model/collective.hpp"
#include "model/loss.hpp"
#include "model/network.hpp"
#include "train/pair_tensors.hpp"
#include "train/train_config.hpp"

namespace glidr::train {

struct Batch {
  torch::Tensor input;  // [B, N, 3] normalised
  model::LossTarget target;
};

/// Frames `index` [B] (int64) of `data`, normalised by `scale` (metres a unit).
Batch make_batch(const PairTensors& data, const torch::Tensor& index, float scale);
/// This rank's frames of the global batch `index` (possibly none); in one process, `index`.
torch::Tensor rank_frames(const torch::Tensor& index, const model::Collective& group);
/// This rank's part of the global batch `index` (rank_frames), with the whole batch's totals for
/// the loss; in one process, make_batch.
Batch rank_batch(const PairTensors& data, const torch::Tensor& index, float scale, const model::Collective& group);

/// The network on the batch's input nodes, and its loss (Network::loss_tensors, weighted).
model::LossTerms batch_loss(model::Generator& net, const Batch& b, const model::LossOptions& loss);

/// Running means of the loss terms over batches.
struct LossSums {
  LossMeans sum;  // each term summed over the batches
  int batches = 0;
  void add(const model::LossTerms& t);
  /// One batch's terms (a rank's part: its share of the whole batch's).
  void add(const LossMeans& batch);
  LossMeans means() const;
};

/// A batch's terms as values; summed over the ranks, the whole batch's.
LossMeans term_values(const model::LossTerms& t);
LossMeans sum_over_ranks(const LossMeans& part, const model::Collective& group);

/// BatchNorm statistics recomputed over `frames` frames spread evenly over `train_set`, in
/// global batches of config.batch (model/batchnorm.hpp). Leaves the network in evaluation mode.
void calibrate(model::Generator& net, const PairTensors& train_set, std::int64_t frames, const TrainOptions& config,
               const model::Collective& group = {});

/// Mean loss terms over `data` in evaluation mode, in global batches of config.batch (each rank
/// runs its part; the sums are the group's).
LossSums evaluate(model::Generator& net, const PairTensors& data, const TrainOptions& config,
                  const model::Collective& group = {});

}  // namespace glidr::train
