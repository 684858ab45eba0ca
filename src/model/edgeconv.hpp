#pragma once
// EdgeConv (DGCNN; GLiDR's "LiDAR graph layer"): a kNN graph rebuilt in the layer's input
// feature space, edge messages h_ij = W [f_j - f_i ; f_i], BatchNorm over the edges,
// LeakyReLU(0.2), max over the neighbours.
//
// Factorised: W [f_j - f_i ; f_i] = W1 f_j + (W2 - W1) f_i = A_j + B_i with A = f W1^T and
// B = f (W2 - W1)^T computed once per node. BatchNorm is a per-channel affine map a x + b, and
// LeakyReLU is increasing, so max_j LReLU(a (A_j + B_i) + b) = LReLU(a (max_j A_j + B_i) + b)
// for a >= 0 (min_j for a < 0). The edge statistics of BatchNorm come from neighbour sums:
// E[x] = E_i[S_i / k + B_i], E[x^2] = E_i[Q_i / k + 2 B_i S_i / k + B_i^2] with S = sum_j A_j,
// Q = sum_j A_j^2. At inference a is folded into W1 and W2 - W1, so that a max serves every
// channel. Nothing of size N x k x C is ever built. In a training group the sums (and the node
// count) are summed over the ranks, so that each rank normalises by the whole batch's statistics.
#include <torch/torch.h>

#include <memory>

#include "model/collective.hpp"

namespace glidr::model {

struct EdgeConvOptions {
  EdgeConvOptions(int in, int out) : in_channels_(in), out_channels_(out) {}
  TORCH_ARG(int, in_channels);
  TORCH_ARG(int, out_channels);
  TORCH_ARG(int, k) = 20;
  TORCH_ARG(double, negative_slope) = 0.2;
  TORCH_ARG(double, momentum) = 0.1;
  TORCH_ARG(double, eps) = 1e-5;
};

class EdgeConvImpl : public torch::nn::Module {
 public:
  explicit EdgeConvImpl(const EdgeConvOptions& options);

  /// features [B, N, C_in], valid [B, N] (bool) -> [B, N, C_out]. Invalid nodes are never
  /// neighbours of valid ones and do not enter the BatchNorm statistics.
  torch::Tensor forward(const torch::Tensor& features, const torch::Tensor& valid);

  EdgeConvOptions options;
  torch::Tensor weight;                     // [C_out, 2 C_in]
  torch::Tensor gamma, beta;                // [C_out] BatchNorm affine
  torch::Tensor running_mean, running_var;  // [C_out] BatchNorm buffers
  std::shared_ptr<const Collective> collective = Collective::one_process();

 private:
  torch::Tensor activate(const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& extreme_max,
                         const torch::Tensor& extreme_min, const torch::Tensor& node_term);
  void update_running(const torch::Tensor& mean, const torch::Tensor& var, double count);
};
TORCH_MODULE(EdgeConv);

}  // namespace glidr::model
