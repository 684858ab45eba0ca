#pragma once
// GLiDR's generator (paper, Sec. 3): four EdgeConv graph layers whose kNN graphs are rebuilt in
// each layer's feature space, then a per-node decoder of 1-D convolutions (linear maps) to x, y, z.
// Registered as the architecture `glidr` (model/network.hpp).
#include <torch/torch.h>

#include <vector>

#include "model/edgeconv.hpp"
#include "model/net_io.hpp"

namespace glidr::model {

struct Architecture;

class GlidrNetImpl : public torch::nn::Module {
 public:
  explicit GlidrNetImpl(const NetOptions& options);
  /// xyz [B, N, 3] normalised, valid [B, N] bool (pixels with a return). Outputs at invalid
  /// nodes are not defined by the method and are never used (losses, metrics and the augmented
  /// scan read valid nodes only). At inference (eval mode, no gradient), each scan's valid nodes
  /// are run alone, which gives them the same outputs, since an invalid node is nobody's
  /// neighbour and BatchNorm uses its running statistics: the work falls with the empty pixels
  /// (the kNN quadratically), and the outputs at invalid nodes are zero (but for a scan with fewer
  /// than k valid nodes, which is run whole).
  NetOutput forward(const torch::Tensor& xyz, const torch::Tensor& valid);
  /// Every node through every layer, as in training.
  NetOutput forward_all_nodes(const torch::Tensor& xyz, const torch::Tensor& valid);

  NetOptions options;

 private:
  std::vector<EdgeConv> layers_;
  torch::nn::Sequential decoder_{nullptr};
};
TORCH_MODULE(GlidrNet);

/// `glidr`: the GLiDR loss (model/loss.hpp) with its topology terms, one stage, data-parallel.
Architecture glidr_architecture();

}  // namespace glidr::model
