#pragma once
// The network's BatchNorm layers as a whole: which parameters are BatchNorm's scale and shift
// (kept out of weight decay: a decayed scale only shrinks what the next layer's normalisation
// undoes), and a calibration pass that recomputes their running statistics.
#include <torch/torch.h>

#include <functional>
#include <vector>

#include "model/glidr_net.hpp"

namespace glidr::model {

struct ParameterGroups {
  std::vector<torch::Tensor> decayed;    // weights and biases
  std::vector<torch::Tensor> batchnorm;  // BatchNorm scale (gamma) and shift (beta)
};
ParameterGroups parameter_groups(Generator& net);

/// Recomputes every BatchNorm's running mean and variance as the plain average over `batches`
/// training-mode forward passes, `forward(t)` running batch t (no gradient is recorded), instead
/// of the momentum average that lags behind the weights during training. The network is left in
/// evaluation mode with its momenta as they were.
void recalibrate_batchnorm(Generator& net, int batches, const std::function<void(int)>& forward);

}  // namespace glidr::model
