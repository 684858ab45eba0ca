#pragma once
// GLiDR's training loss (paper, Eq. for L):
//   L = L1(static, output) + lambda_out L_topo(output) + lambda_128 L_topo(L_128) + lambda_512 L_topo(L_512)
// with L_topo(X) the total persistence of the 0-dim Rips classes of X but the essential one,
// i.e. the length of X's Euclidean minimum spanning tree. The MST is chosen without gradient
// (glidr::topo::persistence_h0); the gradient flows through the lengths of its edges.
#include <torch/torch.h>

#include <string>

#include "model/glidr_net.hpp"

namespace glidr::model {

/// How terms are normalised: "scan" sums each scan's terms (the paper's L1 and total
/// persistence) and averages over the batch; "element" divides the L1 sum by the number of valid
/// coordinates and each persistence sum by its number of MST edges.
enum class LossNorm { Scan, Element };
LossNorm parse_loss_norm(const std::string& name);

struct LossOptions {
  double lambda_out = 1.0, lambda_128 = 1.0, lambda_512 = 1.0;
  bool topology = true;  // false: the "Graph" ablation (L1 only)
  LossNorm norm = LossNorm::Scan;
};

/// L_topo of each scan of points [B, N, D] over its valid nodes [B, N], reduced per `norm`
/// (mean over the batch). Differentiable in `points`.
torch::Tensor topology_loss(const torch::Tensor& points, const torch::Tensor& valid, LossNorm norm);

struct LossTerms {
  torch::Tensor total;  // differentiable
  double l1 = 0, topo_out = 0, topo_128 = 0, topo_512 = 0;
};

/// `target` [B, N, 3] static scan (normalised), `valid` [B, N]: pixels with a return in both the
/// input and the target, the pixels the loss and the metrics look at.
LossTerms glidr_loss(const NetOutput& output, const torch::Tensor& target, const torch::Tensor& valid,
                     const LossOptions& options);

}  // namespace glidr::model
