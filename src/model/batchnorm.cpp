#include "model/batchnorm.hpp"

#include <optional>

#include "model/edgeconv.hpp"

namespace glidr::model {

BatchNormImpl::BatchNormImpl(const BatchNormOptions& o) : options(o) {
  weight = register_parameter("weight", torch::ones({o.channels()}));
  bias = register_parameter("bias", torch::zeros({o.channels()}));
  running_mean = register_buffer("running_mean", torch::zeros({o.channels()}));
  running_var = register_buffer("running_var", torch::ones({o.channels()}));
  num_batches_tracked = register_buffer("num_batches_tracked", torch::tensor(0, torch::kInt64));
}

torch::Tensor BatchNormImpl::forward(const torch::Tensor& x) {
  const bool channels_last = x.dim() == 3;  // [B, N, C] nodes; else [B, C, H, W] pixels
  const std::int64_t C = options.channels();
  if (!is_training()) {  // torch::nn::BatchNorm's own call on [B N, C] or [B, C, H, W]
    const auto input = channels_last ? x.reshape({-1, C}) : x;
    const auto y = torch::batch_norm(input, weight, bias, running_mean, running_var, false, options.momentum(),
                                     options.eps(), at::globalContext().userEnabledCuDNN());
    return channels_last ? y.view_as(x) : y;
  }
  {
    torch::NoGradGuard no_grad;
    num_batches_tracked += 1;
  }
  // Per scan [B, 2 C + 1]: sum x, sum x^2 and the count, then summed over the global batch's scans.
  const std::vector<std::int64_t> within =
      channels_last ? std::vector<std::int64_t>{1} : std::vector<std::int64_t>{2, 3};
  const double per_scan_count = double(channels_last ? x.size(1) : x.size(2) * x.size(3));
  const auto per_scan =
      torch::cat({x.sum(within), (x * x).sum(within), torch::full({x.size(0), 1}, per_scan_count, x.options())}, 1);
  const auto sums = collective->sum_over_scans(per_scan.to(torch::kDouble));
  const double n = std::max(1.0, sums[2 * C].item<double>());
  const auto mean = sums.slice(0, 0, C) / n;
  const auto var = (sums.slice(0, C, 2 * C) / n - mean * mean).clamp_min(0.0);
  {
    torch::NoGradGuard no_grad;
    const double m = options.momentum();
    running_mean.mul_(1 - m).add_(mean.to(running_mean.dtype()), m);
    running_var.mul_(1 - m).add_((var * (n / std::max(1.0, n - 1))).to(running_var.dtype()), m);  // unbiased
  }
  const auto inverse = weight.to(torch::kDouble) / torch::sqrt(var + options.eps());
  const auto scale = inverse.to(x.dtype()), shift = (bias.to(torch::kDouble) - mean * inverse).to(x.dtype());
  if (channels_last) return x * scale + shift;
  return x * scale.view({1, C, 1, 1}) + shift.view({1, C, 1, 1});
}

namespace {

/// Every BatchNorm-like layer with a way to set its momentum (nullopt: leave it) and read it.
struct Layer {
  std::function<void(double)> set_momentum;
  double momentum;
};

std::vector<Layer> batchnorm_layers(torch::nn::Module& network) {
  std::vector<Layer> layers;
  for (const auto& m : network.modules(/*include_self=*/false)) {
    if (auto* e = m->as<EdgeConvImpl>()) {
      layers.push_back({[e](double v) { e->options.momentum(v); }, e->options.momentum()});
    } else if (auto* b = m->as<BatchNormImpl>()) {
      layers.push_back({[b](double v) { b->options.momentum(v); }, b->options.momentum()});
    }
  }
  return layers;
}

}  // namespace

ParameterGroups parameter_groups(torch::nn::Module& network) {
  ParameterGroups groups;
  for (const auto& m : network.modules(/*include_self=*/false)) {
    const bool is_batchnorm = m->as<BatchNormImpl>() != nullptr;
    for (const auto& p : m->named_parameters(/*recurse=*/false)) {
      const bool edge_affine = m->as<EdgeConvImpl>() && (p.key() == "gamma" || p.key() == "beta");
      (is_batchnorm || edge_affine ? groups.batchnorm : groups.decayed).push_back(p.value());
    }
  }
  return groups;
}

void recalibrate_batchnorm(torch::nn::Module& network, int batches, const std::function<void(int)>& forward) {
  auto layers = batchnorm_layers(network);
  {
    torch::NoGradGuard no_grad;
    network.train();
    // Momentum 1 / (t + 1) at batch t makes the running value the mean of the t + 1 batches.
    for (int t = 0; t < batches; ++t) {
      for (auto& l : layers) l.set_momentum(1.0 / double(t + 1));
      forward(t);
    }
  }
  for (auto& l : layers) l.set_momentum(l.momentum);
  network.eval();
}

}  // namespace glidr::model
