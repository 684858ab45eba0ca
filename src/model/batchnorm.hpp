#pragma once
// BatchNorm over the nodes (decoder) or pixels (CNN) that can take its statistics over the ranks
// of a training group, and the network's BatchNorm layers as a whole: which parameters are
// BatchNorm's scale and shift (kept out of weight decay: a decayed scale only shrinks what the
// next layer's normalisation undoes), and a calibration pass that recomputes their running
// statistics.
#include <torch/torch.h>

#include <functional>
#include <memory>
#include <vector>

#include "model/collective.hpp"

namespace glidr::model {

struct BatchNormOptions {
  explicit BatchNormOptions(int channels) : channels_(channels) {}
  TORCH_ARG(int, channels);
  TORCH_ARG(double, momentum) = 0.1;
  TORCH_ARG(double, eps) = 1e-5;
};

/// BatchNorm on nodes x [B, N, C] or pixels x [B, C, H, W], with the parameter and buffer names
/// of torch::nn::BatchNorm1d/2d (weight, bias, running_mean, running_var, num_batches_tracked)
/// and, at inference, their very computation. Training takes the mean and variance over every
/// scan of the global batch, each scan's sums in double added in the batch's order
/// (Collective::sum_over_scans), so that a group of any size normalises with the same bits.
class BatchNormImpl : public torch::nn::Module {
 public:
  explicit BatchNormImpl(const BatchNormOptions& options);
  torch::Tensor forward(const torch::Tensor& x);

  BatchNormOptions options;
  torch::Tensor weight, bias;                                    // [C]
  torch::Tensor running_mean, running_var, num_batches_tracked;  // [C], [C], []
  std::shared_ptr<const Collective> collective = Collective::one_process();
};
TORCH_MODULE(BatchNorm);

struct ParameterGroups {
  std::vector<torch::Tensor> decayed;    // weights and biases
  std::vector<torch::Tensor> batchnorm;  // BatchNorm scale (gamma) and shift (beta)
};
/// The parameters of `network` (every module under it) by group.
ParameterGroups parameter_groups(torch::nn::Module& network);

/// Recomputes every BatchNorm's running mean and variance as the plain average over `batches`
/// training-mode forward passes, `forward(t)` running batch t (no gradient is recorded), instead
/// of the momentum average that lags behind the weights during training. The network is left in
/// evaluation mode with its momenta as they were.
void recalibrate_batchnorm(torch::nn::Module& network, int batches, const std::function<void(int)>& forward);

}  // namespace glidr::model
