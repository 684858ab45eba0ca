#pragma once
// The EdgeConv layer computed naively, the test oracle of the factorised one
// (src/model/edgeconv.hpp): the [B, N, k, C_out] edge tensor materialised, BatchNorm over the
// valid nodes' edges, LeakyReLU, max over the neighbours, in the dtype of `features` (double in
// tests), with the neighbour indices given.
#include <torch/torch.h>

#include "model/edgeconv.hpp"

namespace glidr::test {

inline torch::Tensor naive_edgeconv(const model::EdgeConvImpl& layer, const torch::Tensor& features,
                                    const torch::Tensor& valid, const torch::Tensor& index) {
  const std::vector<std::int64_t> batch_and_nodes = {0, 1};
  const std::int64_t B = features.size(0), N = features.size(1), C = features.size(2), K = index.size(2);
  const auto dtype = features.dtype();
  const auto batch = torch::arange(B, index.options()).view({B, 1, 1}).expand({B, N, K});
  const auto f_j = features.index({batch, index});  // [B, N, K, C]
  const auto f_i = features.unsqueeze(2).expand({B, N, K, C});
  const auto edges = torch::cat({f_j - f_i, f_i}, -1);              // [B, N, K, 2C]
  const auto x = torch::matmul(edges, layer.weight.to(dtype).t());  // [B, N, K, C_out]
  torch::Tensor mean, var;
  if (layer.is_training()) {
    const auto kept = x.index({valid.to(torch::kBool)});  // [valid nodes, K, C_out]
    mean = kept.mean(batch_and_nodes);
    var = kept.var(batch_and_nodes, /*unbiased=*/false);
  } else {
    mean = layer.running_mean.to(dtype);
    var = layer.running_var.to(dtype);
  }
  const auto y = (x - mean) / torch::sqrt(var + layer.options.eps()) * layer.gamma.to(dtype) + layer.beta.to(dtype);
  return std::get<0>(torch::leaky_relu(y, layer.options.negative_slope()).max(2));
}

}  // namespace glidr::test
