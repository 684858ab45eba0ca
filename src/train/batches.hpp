#pragma once
// Batches of a split in memory and the passes over them shared by training and diagnostics:
// the loss of a batch, the BatchNorm calibration and the validation pass.
#include <torch/torch.h>

#include "model/glidr_net.hpp"
#include "model/loss.hpp"
#include "train/pair_tensors.hpp"
#include "train/train_config.hpp"

namespace glidr::train {

struct Batch {
  torch::Tensor input;  // [B, N, 3] normalised
  model::LossTarget target;
};

/// Frames `index` [B] (int64) of `data`, normalised by `scale` (metres a unit).
Batch make_batch(const PairTensors& data, const torch::Tensor& index, float scale);

/// The network on the batch's input nodes, and its loss.
model::LossTerms batch_loss(model::Generator& net, const Batch& b, const model::LossOptions& loss);

/// Running means of the loss terms over batches.
struct LossSums {
  double total = 0, l1 = 0, topo_out = 0, topo_128 = 0, topo_512 = 0, return_bce = 0;
  int batches = 0;
  void add(const model::LossTerms& t);
  double mean(double v) const { return batches ? v / batches : 0.0; }
  LossMeans means() const;
};

/// BatchNorm statistics recomputed over `frames` frames spread evenly over `train_set`, in
/// batches of config.batch (model/batchnorm.hpp). Leaves the network in evaluation mode.
void calibrate(model::Generator& net, const PairTensors& train_set, std::int64_t frames, const TrainOptions& config);

/// Mean loss terms over `data` in evaluation mode, in batches of config.batch.
LossSums evaluate(model::Generator& net, const PairTensors& data, const TrainOptions& config);

}  // namespace glidr::train
