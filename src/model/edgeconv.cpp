#include "model/edgeconv.hpp"

#include <cmath>

#include "model/edge_ops.hpp"

namespace glidr::model {
namespace {
const std::vector<std::int64_t> kBatchAndNodes = {0, 1};
}  // namespace

EdgeConvImpl::EdgeConvImpl(const EdgeConvOptions& o) : options(o) {
  weight = register_parameter("weight", torch::empty({o.out_channels(), 2 * o.in_channels()}));
  // Kaiming-uniform as torch's Conv2d/Linear default.
  torch::nn::init::kaiming_uniform_(weight, std::sqrt(5.0));
  gamma = register_parameter("gamma", torch::ones({o.out_channels()}));
  beta = register_parameter("beta", torch::zeros({o.out_channels()}));
  running_mean = register_buffer("running_mean", torch::zeros({o.out_channels()}));
  running_var = register_buffer("running_var", torch::ones({o.out_channels()}));
}

void EdgeConvImpl::update_running(const torch::Tensor& mean, const torch::Tensor& var, double count) {
  torch::NoGradGuard no_grad;
  const double m = options.momentum();
  running_mean.mul_(1 - m).add_(mean.detach(), m);
  running_var.mul_(1 - m).add_(var.detach() * (count / std::max(1.0, count - 1)), m);  // unbiased, as BatchNorm
}

torch::Tensor EdgeConvImpl::activate(const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& extreme_max,
                                     const torch::Tensor& extreme_min, const torch::Tensor& node_term) {
  const auto extreme = torch::where(a >= 0, extreme_max, extreme_min);
  return torch::leaky_relu(a * (extreme + node_term) + b, options.negative_slope());
}

torch::Tensor EdgeConvImpl::forward(const torch::Tensor& features, const torch::Tensor& valid) {
  const int c_in = options.in_channels();
  const int k = options.k();
  const auto index = knn_indices(features, valid, k);
  const auto w1 = weight.slice(1, 0, c_in), w2 = weight.slice(1, c_in, 2 * c_in);
  if (!is_training() && !torch::GradMode::is_enabled()) {
    // Inference: the BatchNorm scale a folded into the weights, a (A_j + B_i) = (a W1) f_j +
    // (a (W2 - W1)) f_i, turns the min of the channels with a < 0 into a max as well.
    const auto a = (gamma / torch::sqrt(running_var + options.eps())).unsqueeze(1);  // [C_out, 1]
    const auto scaled = parallel_linear(features, a * w1);
    const auto node = parallel_linear(features, a * (w2 - w1));
    return edge_max_activation(scaled, node, index, beta - a.squeeze(1) * running_mean, options.negative_slope());
  }
  const auto A = parallel_linear(features, w1);          // [B, N, C_out]: the neighbour's term
  const auto node = parallel_linear(features, w2 - w1);  // [B, N, C_out]: the node's own term
  const double kk = double(index.size(2));

  torch::Tensor mean, var;
  if (is_training()) {
    const auto weights = valid.to(A.dtype()).unsqueeze(-1);  // [B, N, 1]
    const auto S = neighbour_sum(A, index), Q = neighbour_sum(A * A, index);
    // Per scan [B, 2 C_out + 1]: the sums of x and x^2 over its edges (divided by k) and its node
    // count, then summed over the global batch's scans in its order (any world size, same bits).
    const auto per_scan = torch::cat({((S / kk + node) * weights).sum(1),
                                      ((Q / kk + 2.0 * node * S / kk + node * node) * weights).sum(1), weights.sum(1)},
                                     1);
    const auto sums = collective->sum_over_scans(per_scan.to(torch::kDouble));
    const int c_out = options.out_channels();
    const double count = std::max(1.0, sums[2 * c_out].item<double>());
    const auto mean_wide = sums.slice(0, 0, c_out) / count;
    mean = mean_wide.to(A.dtype());
    var = (sums.slice(0, c_out, 2 * c_out) / count - mean_wide * mean_wide).clamp_min(0.0).to(A.dtype());
    update_running(mean, var, count * kk);
  } else {
    mean = running_mean;
    var = running_var;
  }
  const auto a = gamma / torch::sqrt(var + options.eps());
  const auto b = beta - a * mean;
  const auto extrema = neighbour_extrema(A, index);
  return activate(a, b, extrema.max, extrema.min, node);
}

}  // namespace glidr::model
