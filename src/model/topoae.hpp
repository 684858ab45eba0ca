#pragma once
// Topological Autoencoders (Moor et al., "Topological Autoencoders", ICML 2020), one of the
// paper's Table 1 baselines, as the GLiDR authors ran it on LiDAR (KshitijBhat/topological-
// autoencoders: experiments/train_model/DytoSt, src/models/submodules.py DeepAE_64_128): an MLP
// autoencoder of the flattened scan, 3 N -> 1000 -> 500 -> 250 -> a 2-d code, each hidden layer
// Linear, ReLU, BatchNorm, and the mirrored decoder to the static scan's nodes; trained with the
// reconstruction loss plus lambda_latent times the signature loss (Moor et al., Eq. 3) between
// the batch's inputs and their codes, each scan of the batch one point (model/loss.hpp:
// latent_signature_loss).
//
// Differences from that code: our reconstruction loss (L1 over the nodes with a return in input
// and target, and the return head), not a mean squared error over every pixel; no tanh at the
// output (our coordinates are not bounded to [-1, 1], which the fork's data were not either); the
// distances of each set divided by its own RMS pairwise distance (our signature loss, shared with
// the `matched` topology terms), not the input's by sqrt(4 C H W) and the code's by a learned
// scale; with the 1/2 factors of the paper's equation, which the released code leaves out.
#include <torch/torch.h>

#include "model/net_io.hpp"

namespace glidr::model {

constexpr int kTopoAeLatent = 2;  // DeepAE_64_128's code

class TopoAeImpl : public torch::nn::Module {
 public:
  explicit TopoAeImpl(const NetOptions& options);
  /// The dynamic scan's nodes xyz [B, N, 3] (normalised), valid [B, N], through the encoder and
  /// the decoder.
  NetOutput forward(const torch::Tensor& xyz, const torch::Tensor& valid);

  /// forward's output with what the signature loss compares: the input as the encoder reads it
  /// and its code.
  struct Coded {
    NetOutput output;
    torch::Tensor input;  // [B, 3 N]: the flattened input, zero at empty pixels, detached
    torch::Tensor code;   // [B, 2]
  };
  Coded forward_coded(const torch::Tensor& xyz, const torch::Tensor& valid);

  NetOptions options;

 private:
  torch::nn::Sequential encoder_{nullptr}, decoder_{nullptr};
};
TORCH_MODULE(TopoAe);

struct Architecture;
/// `topoae`: the reconstruction loss plus lambda_latent times latent_signature_loss (model/loss.hpp)
/// between forward_coded's input and code; one stage, the run's optimiser.
Architecture topoae_architecture();

}  // namespace glidr::model
