#pragma once
// GLiDR's training loss (paper, Eq. for L):
//   L = L1(static, output) + lambda_out T(output) + lambda_128 T(L_128) + lambda_512 T(L_512)
//       [+ lambda_return BCE(return head)]
// with T one of the topology variants below, chosen with `--topo`:
//  - paper: T(X) the total persistence of the 0-dim Rips classes of X but the essential one,
//    i.e. the length of X's Euclidean minimum spanning tree (Eq. 2; absolute: it looks at no
//    target and falls only when the points contract).
//  - authors-code: the released code's term (prashkmr/GLiDR, topologylayer's level-set layer):
//    the superlevel-set H0 of the first 16 values of a tensor on a 4 x 4 grid, the sum of its
//    lifetimes but the largest, the essential class's death taken as -1. Its tensors: the output's
//    x of the first 16 valid nodes, and the raw edge features [f_j - f_i; f_i] of the inputs of
//    EdgeConv layers 2 (128 channels) and 3 (256 channels), whose first 16 values are channel 0
//    of f_j - f_i over the 16 nearest neighbours (self first) of the first valid node.
//  - matched: minimised when the output has the target's topology. Output: the 1-Wasserstein
//    distance between the H0 deaths of output and target (same nodes, every birth 0: the sum over
//    sorted deaths of |d_k(out) - d_k(target)|). Embeddings: the signature loss of Moor et al.
//    (Topological Autoencoders, ICML 2020) between the target's x, y, z and the embedding, over
//    both sets' MST edges, each set's distances divided by its own RMS pairwise distance, so that
//    a global scale (or shift) of the embedding changes nothing.
// The MSTs (and diagram pairings) are chosen without gradient (glidr::topo); the gradient flows
// through the distances or values they pick.
//
// Nodes: the network runs every pixel with a return in its input (`input_valid`), as at inference.
// L1 and the topology terms look at the pixels with a return in both input and target
// (`both_valid`); a network with a return head also learns, at every input node, whether the
// static scene has a return there (binary cross-entropy with logits).
#include <torch/torch.h>

#include <string>
#include <vector>

#include "model/net_io.hpp"
#include "topo/persistence_h0.hpp"

namespace glidr::model {

/// How terms are normalised: "scan" sums each scan's terms (the paper's L1 and total
/// persistence) and averages over the batch; "element" divides the L1 sum by the number of valid
/// coordinates and each topology sum by its number of edges.
enum class LossNorm { Scan, Element };
LossNorm parse_loss_norm(const std::string& name);
std::string loss_norm_name(LossNorm norm);

enum class Topology { None, Paper, AuthorsCode, Matched };
Topology parse_topology(const std::string& name);
std::string topology_name(Topology topology);

struct LossOptions {
  Topology topology = Topology::Paper;  // None: the "Graph" ablation (L1 only)
  double lambda_out = 1.0, lambda_128 = 1.0, lambda_512 = 1.0;
  double lambda_return = 1.0;  // the return head's BCE, when the network has one
  double lambda_latent = 1.0;  // TopoAE's signature loss between inputs and codes (model/topoae.hpp)
  /// The adversarial terms' weight, times each network's own (DSLR's 10, MOVES' 1): 1/128 gives
  /// DSLR's stage 3 the weight of its release, which divides a mean BCE by its batch of 128.
  double adversarial_scale = 1.0;
  LossNorm norm = LossNorm::Scan;
};

/// One batch's targets.
struct LossTarget {
  torch::Tensor xyz;          // [B, N, 3] the static scan, normalised
  torch::Tensor both_valid;   // [B, N] bool: a return in input and target
  torch::Tensor input_valid;  // [B, N] bool: the network's nodes
  /// `matched` only: each scan's target H0 over its both_valid nodes (node indices), or empty to
  /// compute them here.
  std::vector<const topo::H0Result*> h0;
  /// When this batch is one rank's part of a larger one (distributed training), the whole
  /// batch's scans and both_valid / input_valid node counts, so that the ranks' losses (and
  /// gradients) sum to the whole batch's; 0: this batch's own.
  struct Totals {
    double scans = 0, both_valid = 0, input_valid = 0;
  } totals;
  /// [B, N] bool: a return in the target (DSLR's static autoencoder, model/dslr.hpp; the GLiDR
  /// loss does not read it).
  torch::Tensor static_valid;
};

/// The target's H0 of one scan: its x, y, z [N, 3] (normalised) over `valid` [N].
topo::H0Result target_h0(const torch::Tensor& xyz, const torch::Tensor& valid);

/// The `paper` term of each scan of points [B, N, D] over its valid nodes [B, N], reduced per
/// `norm` (mean over the batch). Differentiable in `points`.
torch::Tensor topology_loss(const torch::Tensor& points, const torch::Tensor& valid, LossNorm norm);

/// `matched`, output: sum_k |d_k(points) - d_k(target)| over sorted H0 deaths (mean over the
/// batch; `element`: per edge), the target's deaths the lengths of its MST edges `target` in
/// `target_xyz` [B, N, 3].
torch::Tensor diagram_loss(const torch::Tensor& points, const torch::Tensor& target_xyz, const torch::Tensor& valid,
                           const std::vector<const topo::H0Result*>& target, LossNorm norm);

/// `matched`, embeddings: the signature loss between the target x, y, z [B, N, 3] and `embedding`
/// [B, N, D] over their valid nodes, each set's distances divided by its RMS pairwise distance.
torch::Tensor signature_loss(const torch::Tensor& embedding, const torch::Tensor& target_xyz,
                             const torch::Tensor& valid, const std::vector<const topo::H0Result*>& target,
                             LossNorm norm);

/// TopoAE's term (Moor et al. 2020, Eq. 3): the signature loss between the batch's inputs `input`
/// [B, D] and their codes `code` [B, L], each scan one point (over the MST edges of both sets,
/// each set's distances divided by its RMS pairwise distance). Zero for a batch of one scan.
torch::Tensor latent_signature_loss(const torch::Tensor& code, const torch::Tensor& input);

/// `authors-code`: the released cost of values [B, 16] (mean over the batch).
torch::Tensor authors_code_loss(const torch::Tensor& values);
/// The 16 values of the edge-feature tensor of `features` [B, N, C] (a layer's input) over its
/// valid nodes: channel 0 of f_j - f_i for the 16 nearest neighbours j (self first) of the first
/// valid node i. A scan with fewer than 16 valid nodes gives zeros.
torch::Tensor authors_code_edge_values(const torch::Tensor& features, const torch::Tensor& valid);
/// The 16 values of the output: x of the first 16 valid nodes (zeros past the last valid node).
torch::Tensor authors_code_output_values(const torch::Tensor& xyz, const torch::Tensor& valid);

/// Each term as a tensor (undefined when off), unweighted.
struct LossTensors {
  torch::Tensor l1, topo_out, topo_128, topo_512, return_bce, topo_latent;
};
LossTensors loss_tensors(const NetOutput& output, const LossTarget& target, const LossOptions& options);

struct LossTerms {
  torch::Tensor total;  // differentiable
  double l1 = 0, topo_out = 0, topo_128 = 0, topo_512 = 0, return_bce = 0;
  double adversarial = 0;    // DSLR's discriminator terms (model/dslr.hpp), unweighted
  double topo_latent = 0;    // TopoAE's signature loss (model/topoae.hpp), unweighted
  double contrastive = 0;    // MOVES' triplet term (model/moves.hpp), unweighted
  double discriminator = 0;  // MOVES' discriminator step loss (model/moves.hpp)
};

/// The weighted sum of loss_tensors.
LossTerms glidr_loss(const NetOutput& output, const LossTarget& target, const LossOptions& options);
/// The weighted sum of terms `t` (the defined ones) with their values.
LossTerms weighted_terms(const LossTensors& t, const LossOptions& options);

}  // namespace glidr::model
