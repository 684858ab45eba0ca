#pragma once
// DSLR (Kumar et al., "DSLR: Dynamic to Static LiDAR Scan Reconstruction Using Adversarially
// Trained Autoencoder", AAAI 2021), one of the paper's Table 1 baselines, as its released code
// (dslrproject/dslr: models512.py, autoencoder.py, discriminator.py, adversarial_training.py)
// trains it, in three stages:
//   1. an autoencoder E_s + G of static scans, L1 reconstruction;
//   2. E_s + G and a discriminator D of latent-code pairs trained together (one optimiser, a
//      cooperative step, not a minimax game): L_rec (each of a static scan s1, the pair's static
//      s2 and dynamic d2 reconstructing itself) + lambda_adv L_D, with
//      L_D = [BCE(D(z(s1), z(s2)), 1) + BCE(D(z(s1), z(d2)), 0)] / 2;
//   3. a dynamic encoder E_d, a copy of E_s, trained alone (E_s, G and D frozen) so that
//      G(E_d(d2)) reconstructs s2 and D takes (E_s(s1), E_d(d2)) for a static pair:
//      L1(G(E_d(d2)), s2) + lambda_adv BCE(D(z(s1), E_d(d2)), 1).
// At inference a dynamic scan goes through E_d and G (E_s before stage 3 has begun).
//
// The encoder's six stride-2 (or 1) convolutions with the code's channels (64, 128, 128, 256, 256,
// 512), BatchNorm where the code has it, LeakyReLU 0.2, then a convolution over what is left
// (1 x 4) to a 160-d code; the decoder mirrors it with transposed convolutions, BatchNorm and
// ReLU. Differences from the code, for our data: each layer halves the image's height and width
// until they reach 1 and 4 (the code's kernels are tuned to its 40 x 256 crop), 4 x 4 kernels
// throughout; the decoder writes x, y, z (and the return logit) by default, or with
// NetOptions::coordinates "polar" the code's (depth, height) with its column's azimuth, plus an
// offset within the column that the code does not have (at our 128 columns, 2.8 deg each, a fixed
// azimuth would misplace a point at 20 m by up to 0.5 m); no tanh (our coordinates are not bounded
// to [-1, 1]); the encoder reads x, y, z with zeros at empty pixels by default, or with
// NetOptions::input "filled-polar" the code's (depth, height) with every empty pixel filled by
// repeated max-pooling (utils512.py's remove_zeros; net_io.hpp), though from the farthest
// neighbour's range and height together, where the code pools the two channels apart.
// `glidr diagnose` showed the x, y, z decoder collapsing to near the mean training scan (its
// validation L1 221.4 against the mean scan's 222.7 and the identity's 97.4, its outputs moving
// 1.7 m from scan to scan where the targets move 5.9 m), and the return head (ours, not the
// code's) undoing stage 3: it learns "a return everywhere" from stages 1 and 2, whose scans
// reconstruct themselves, and its cross-entropy against the static target then drives E_d
// (experiments/baselines/diagnosis/: train DSLR with --coordinates polar --no-return-head). The discriminator is the
// code's: Linear 320-160-80-40-20-1 with sigmoids between, the last sigmoid folded into the loss's BCE-with-logits.
#include <torch/torch.h>

#include <vector>

#include "model/loss.hpp"
#include "model/net_io.hpp"

namespace glidr::model {

constexpr int kDslrLatent = 160;  // the code's z_dim

class DslrEncoderImpl : public torch::nn::Module {
 public:
  explicit DslrEncoderImpl(const NetOptions& options);
  /// A scan's nodes xyz [B, N, 3] (normalised), valid [B, N], as an image -> the code [B, 160].
  torch::Tensor forward(const torch::Tensor& xyz, const torch::Tensor& valid);

 private:
  NetOptions options_;
  torch::nn::Sequential layers_{nullptr};
};
TORCH_MODULE(DslrEncoder);

class DslrDecoderImpl : public torch::nn::Module {
 public:
  explicit DslrDecoderImpl(const NetOptions& options);
  /// code [B, 160] -> the scan's nodes: xyz [B, N, 3] and the return logit.
  NetOutput forward(const torch::Tensor& code);

 private:
  NetOptions options_;
  torch::nn::Sequential layers_{nullptr};
};
TORCH_MODULE(DslrDecoder);

class LatentDiscriminatorImpl : public torch::nn::Module {
 public:
  LatentDiscriminatorImpl();
  /// The logit [B] that (a, b), each [B, 160], are the codes of two static scans.
  torch::Tensor forward(const torch::Tensor& a, const torch::Tensor& b);

 private:
  torch::nn::Sequential layers_{nullptr};
};
TORCH_MODULE(LatentDiscriminator);

class DslrImpl : public torch::nn::Module {
 public:
  explicit DslrImpl(const NetOptions& options);
  /// The dynamic scan's nodes xyz [B, N, 3] (normalised), valid
  /// [B, N], through E_d (E_s before stage 3) and G.
  NetOutput forward(const torch::Tensor& xyz, const torch::Tensor& valid);

  /// The training stage (1-3) reached; 0 before training. Stored in checkpoints (a buffer).
  int stage() const;
  /// Enters `stage`: only its modules keep requires_grad (1: E_s and G; 2: E_s, G and D; 3: E_d),
  /// and on first entering stage 3, E_d becomes a copy of E_s.
  void begin_stage(int stage);
  /// The parameters `stage` trains.
  std::vector<torch::Tensor> stage_parameters(int stage);
  /// In stage 3 the frozen modules stay in evaluation mode (their BatchNorm statistics frozen).
  void train(bool on = true) override;

  NetOptions options;
  DslrEncoder encoder_static{nullptr}, encoder_dynamic{nullptr};
  DslrDecoder decoder{nullptr};
  LatentDiscriminator discriminator{nullptr};

 private:
  torch::Tensor stage_;  // [] int64
};
TORCH_MODULE(Dslr);

struct DslrLossOptions {
  double lambda_adv = 10.0;  // the code's weight of the discriminator terms
};

/// One training batch's loss in `stage` (1-3). `input` [B, N, 3] is the dynamic scan, `target`
/// the static one (target.static_valid: its returns); the static scan s1 that anchors each pair
/// is the next scan of the batch (the last takes the first; a batch of one pairs a scan with
/// itself, as the code's pairs of a block with itself do). Reconstructions use `loss`'s L1 and
/// return terms; terms.adversarial holds L_D (stage 2) or the generator's BCE (stage 3).
LossTerms dslr_loss(Dslr& net, const torch::Tensor& input, const LossTarget& target, int stage, const LossOptions& loss,
                    const DslrLossOptions& options = {});

/// The epochs of DSLR's three stages in a run of `epochs` that does not give them: a sixth (at
/// least one) for the joint discriminator stage, the rest halved between the autoencoder and the
/// adversarial stage (6: 2, 1, 3).
std::vector<int> dslr_stage_epochs(int epochs);

struct Architecture;
/// `dslr`: three stages (dslr_loss), each with the released code's Adam: stage 1 (autoencoder.py)
/// lr 1e-3, betas 0.9 / 0.999, no decay; 2 (discriminator.py) 6e-4, 0.1 / 0.999, 1e-5; 3
/// (adversarial_training.py) 1e-3, 0.1 / 0.999, 1e-5, over the stage's modules, at a constant rate.
Architecture dslr_architecture();

}  // namespace glidr::model
