#include "model/batchnorm.hpp"

#include <optional>

namespace glidr::model {
namespace {

/// Every BatchNorm-like layer with a way to set its momentum (nullopt: leave it) and read it.
struct Layer {
  std::function<void(double)> set_momentum;
  double momentum;
};

std::vector<Layer> batchnorm_layers(Generator& net) {
  std::vector<Layer> layers;
  for (const auto& m : net.module()->modules(/*include_self=*/false)) {
    if (auto* e = m->as<EdgeConvImpl>()) {
      layers.push_back({[e](double v) { e->options.momentum(v); }, e->options.momentum()});
    } else if (auto* b1 = m->as<torch::nn::BatchNorm1dImpl>()) {
      layers.push_back({[b1](double v) { b1->options.momentum(v); }, b1->options.momentum().value_or(0.1)});
    } else if (auto* b2 = m->as<torch::nn::BatchNorm2dImpl>()) {
      layers.push_back({[b2](double v) { b2->options.momentum(v); }, b2->options.momentum().value_or(0.1)});
    }
  }
  return layers;
}

}  // namespace

ParameterGroups parameter_groups(Generator& net) {
  ParameterGroups groups;
  for (const auto& m : net.module()->modules(/*include_self=*/false)) {
    const bool is_batchnorm = m->as<torch::nn::BatchNorm1dImpl>() || m->as<torch::nn::BatchNorm2dImpl>();
    for (const auto& p : m->named_parameters(/*recurse=*/false)) {
      const bool edge_affine = m->as<EdgeConvImpl>() && (p.key() == "gamma" || p.key() == "beta");
      (is_batchnorm || edge_affine ? groups.batchnorm : groups.decayed).push_back(p.value());
    }
  }
  return groups;
}

void recalibrate_batchnorm(Generator& net, int batches, const std::function<void(int)>& forward) {
  auto layers = batchnorm_layers(net);
  {
    torch::NoGradGuard no_grad;
    net.module()->train();
    // Momentum 1 / (t + 1) at batch t makes the running value the mean of the t + 1 batches.
    for (int t = 0; t < batches; ++t) {
      for (auto& l : layers) l.set_momentum(1.0 / double(t + 1));
      forward(t);
    }
  }
  for (auto& l : layers) l.set_momentum(l.momentum);
  net.module()->eval();
}

}  // namespace glidr::model
