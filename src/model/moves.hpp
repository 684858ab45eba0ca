#pragma once
// MOVES (Kumar et al., 2023, "MOVES: Movable and Moving LiDAR Scene Segmentation in Label-Free
// Settings using Static Reconstruction"), one of the paper's Table 1 baselines, as its released
// code (prashkmr/MOVES: models512.py, ard/MOVES.py, carla/MOVES.py) trains it, without its
// domain-adaptation branch (KITTI from CARLA: out of scope here, our pairs are the target
// domain). One encoder E and decoder G (DSLR's, model/dslr.hpp: a 160-d code), and a "couple"
// discriminator D of code pairs (DSLR's layers, a sigmoid on its output), trained as a
// least-squares GAN, one discriminator step and one generator step per batch, each with its own
// Adam (lr 1e-4, betas 0.5 / 0.999):
//   D: 1/2 [mean (D(E(s_i), E(s')) - 1)^2 + mean D(E(d_i), E(s'))^2]
//   E, G: mean (D(E(d_i), E(s')) - 1)^2 + L1(G(E(d_i)), s_i) + lambda_c T(E(s_i), E(s'), E(d_i))
// with s_i, d_i a pair's static and dynamic scans, s' a static scan of another scene (the
// batch's next pair's) and T the triplet margin loss of the code with distance 1 - cosine and
// margin 1: the anchor E(s_i) pulled towards the other static scene's code and pushed from its
// own dynamic twin's, the hardest negative there is (the same scene, only the objects differ;
// the code's only "mining"). In the released code T is added to the discriminator's loss, whose
// gradient never reaches E (it is cleared before the generator step), so it has no effect; here it
// is in the generator's loss, as the paper intends (weight 1).
#include <torch/torch.h>

#include "model/dslr.hpp"

namespace glidr::model {

class MovesImpl : public torch::nn::Module {
 public:
  explicit MovesImpl(const NetOptions& options);
  /// The dynamic scan's nodes xyz [B, N, 3] (normalised), valid [B, N], through E and G.
  NetOutput forward(const torch::Tensor& xyz, const torch::Tensor& valid);

  NetOptions options;
  DslrEncoder encoder{nullptr};
  DslrDecoder decoder{nullptr};
  LatentDiscriminator discriminator{nullptr};

  std::vector<torch::Tensor> generator_parameters();  // E and G
};
TORCH_MODULE(Moves);

struct MovesLossOptions {
  double lambda_contrastive = 1.0;
  double margin = 1.0;  // the triplet loss's (PyTorch's default, as the code uses it)
};

/// The discriminator's step loss on a batch (`input` the dynamic scans, `target` the static
/// ones; s' the next scan's static, as in dslr_loss); the codes are computed without gradient.
/// terms.adversarial holds it.
LossTerms moves_discriminator_loss(Moves& net, const torch::Tensor& input, const LossTarget& target);

/// The generator's step loss: its adversarial term (terms.adversarial), the reconstruction of
/// `loss` (L1 and the return head) and the triplet term (terms.contrastive).
LossTerms moves_generator_loss(Moves& net, const torch::Tensor& input, const LossTarget& target,
                               const LossOptions& loss, const MovesLossOptions& options = {});

struct Architecture;
/// `moves`: one stage, a discriminator step (the critic) then the generator's on every batch, each
/// with MOVES' Adam (MOVES.py: lr 1e-4, betas 0.5 / 0.999, a constant rate).
Architecture moves_architecture();

/// The triplet margin loss with distance 1 - cosine similarity of codes [B, L], mean over B.
torch::Tensor cosine_triplet_loss(const torch::Tensor& anchor, const torch::Tensor& positive,
                                  const torch::Tensor& negative, double margin);

}  // namespace glidr::model
