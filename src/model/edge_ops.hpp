#pragma once
// The graph operations EdgeConv is factorised into, so that the N x k x C edge tensor is never
// built: k-nearest-neighbour indices in feature space, and reductions of node features over each
// node's neighbours (max, min, sum) with their gradients.
#include <torch/torch.h>

namespace glidr::model {

/// Indices [B, N, k] (int64) of the k nearest nodes of every node in `features` [B, N, C]
/// (squared Euclidean distance, the node itself included, as in DGCNN), nearest first, equal
/// distances by index. Nodes with valid[b, j] == false, or a NaN or Inf feature, are chosen only
/// when fewer than k valid nodes exist (then by index). C <= 3 (x, y, z) takes a k-d tree; wider
/// features the leaf-tiled Gram route of model/feature_knn.hpp. No gradient.
torch::Tensor knn_indices(const torch::Tensor& features, const torch::Tensor& valid, int k);

/// Over each node's neighbours, the maximum and the minimum of `values` [B, N, C]:
/// out[b, i, c] = max_j values[b, index[b, i, j], c]. Differentiable in `values` (the gradient
/// goes to the arg max / arg min).
struct Extrema {
  torch::Tensor max, min;  // [B, N, C]
};
Extrema neighbour_extrema(const torch::Tensor& values, const torch::Tensor& index);

/// sum_j values[b, index[b, i, j], c], differentiable in `values`.
torch::Tensor neighbour_sum(const torch::Tensor& values, const torch::Tensor& index);

/// Evaluation only (no gradient): EdgeConv's output LReLU(max_j values_j + node + bias) per
/// channel, in one pass without intermediate tensors (the BatchNorm scale folded into `values`
/// and `node` by the caller). values, node [B, N, C]; index [B, N, k]; bias [C].
torch::Tensor edge_max_activation(const torch::Tensor& values, const torch::Tensor& node, const torch::Tensor& index,
                                  const torch::Tensor& bias, double negative_slope);

/// x [..., C_in] times weight [C_out, C_in] transposed (a linear map without bias), its rows
/// split into tasks on the TBB pool, each a single-threaded product. Differentiable in both.
torch::Tensor parallel_linear(const torch::Tensor& x, const torch::Tensor& weight);

}  // namespace glidr::model
