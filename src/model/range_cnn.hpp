#pragma once
// The "ConvNets" baseline of the paper's ablations: a range-image encoder-decoder of comparable
// size (four 3 x 3 convolutions, three of them strided, three transposed ones back, BatchNorm and
// LeakyReLU 0.2), trained with the GLiDR loss. Registered as the architecture `cnn` (model/network.hpp).
#include <torch/torch.h>

#include "model/net_io.hpp"

namespace glidr::model {

struct Architecture;

class RangeCnnImpl : public torch::nn::Module {
 public:
  explicit RangeCnnImpl(const NetOptions& options);
  /// As GlidrNet's; nodes are the pixels of the height x width image, row-major.
  NetOutput forward(const torch::Tensor& xyz, const torch::Tensor& valid);

  NetOptions options;

 private:
  torch::nn::Sequential encoder_{nullptr}, decoder_{nullptr};
};
TORCH_MODULE(RangeCnn);

/// `cnn`: the GLiDR loss (its output term; it has no embeddings), one stage, data-parallel.
Architecture range_cnn_architecture();

}  // namespace glidr::model
