#pragma once
// GLiDR's generator (paper, Sec. 3): four EdgeConv graph layers whose kNN graphs are rebuilt in
// each layer's feature space, then a per-node decoder of 1-D convolutions (linear maps) to x, y, z.
// Also the "ConvNets" baseline of the ablations: a range-image encoder-decoder of comparable size.
#include <torch/torch.h>

#include <string>
#include <vector>

#include "model/edgeconv.hpp"

namespace glidr::model {

struct NetOptions {
  std::string arch =
      "glidr";  // glidr, cnn, dslr (model/dslr.hpp), moves (model/moves.hpp) or topoae (model/topoae.hpp)
  std::vector<int> widths = {64, 128, 256, 512};  // EdgeConv outputs: L_128 after layer 2, L_512 after 4
  std::vector<int> decoder = {256, 128, 64};      // hidden widths of the decoder, then 3
  int k = 20;
  bool residual = false;  // predict offsets from the input (not in the paper)
  /// A fourth output per node: the logit that the static scene has a return at the node's pixel
  /// (not in the paper; it makes a dynamic object in front of the sky "no static point here").
  bool return_head = true;
  int height = 16, width = 128;  // the input range image (N = height * width nodes)
  float scale = 50.f;            // metres per unit of the normalised coordinates
};

/// The network's outputs, in normalised units (metres / scale).
struct NetOutput {
  torch::Tensor xyz;            // [B, N, 3]
  torch::Tensor return_logit;   // [B, N] (with a return head): the static scene has a return
  torch::Tensor embedding_64;   // [B, N, widths[0]] (GLiDR only): the 1st layer's output
  torch::Tensor embedding_128;  // [B, N, widths[1]] (GLiDR only): L_128, the 2nd layer's
  torch::Tensor embedding_512;  // [B, N, widths[3]] (GLiDR only): L_512, the 4th layer's
  torch::Tensor code;           // [B, 2] (TopoAE only): each scan's latent code
  torch::Tensor code_input;     // [B, 3 N] (TopoAE only): the flattened input it encodes, detached
};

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

class RangeCnnImpl : public torch::nn::Module {
 public:
  explicit RangeCnnImpl(const NetOptions& options);
  /// Same interface as GlidrNet; nodes are the pixels of the height x width image, row-major.
  NetOutput forward(const torch::Tensor& xyz, const torch::Tensor& valid);

  NetOptions options;

 private:
  torch::nn::Sequential encoder_{nullptr}, decoder_{nullptr};
};
TORCH_MODULE(RangeCnn);

/// The range-image networks' input: xyz [B, N, 3] (zero where `valid` [B, N] is false) as an
/// image [B, 3, height, width].
torch::Tensor node_image(const torch::Tensor& xyz, const torch::Tensor& valid, const NetOptions& options);
/// A range-image network's output image y [B, 3 or 4, height, width] as node outputs: x, y, z
/// (plus `xyz`, when options.residual) and the return logit.
void split_image_outputs(const torch::Tensor& y, const torch::Tensor& xyz, const NetOptions& options, NetOutput& out);

/// DSLR, MOVES and TopoAE: baselines that decode a scan from its code (no offsets, no GLiDR
/// topology terms) and pair the scans of a batch in their losses (one process).
bool decodes_a_code(const NetOptions& options);

class DslrImpl;
class TopoAeImpl;
class MovesImpl;
/// Any of the networks behind one interface, chosen by options.arch.
class Generator {
 public:
  explicit Generator(const NetOptions& options);
  NetOutput forward(const torch::Tensor& xyz, const torch::Tensor& valid);
  std::shared_ptr<torch::nn::Module> module() const;
  const NetOptions& options() const { return options_; }
  /// The ranks over which every BatchNorm (EdgeConv's included) takes its training statistics
  /// (null: this process's batch alone).
  void set_collective(std::shared_ptr<const Collective> collective);
  /// The DSLR network (arch dslr), for its staged training; null otherwise.
  std::shared_ptr<DslrImpl> dslr() const { return dslr_; }
  /// The MOVES network (arch moves), for its adversarial training; null otherwise.
  std::shared_ptr<MovesImpl> moves() const { return moves_; }

 private:
  NetOptions options_;
  GlidrNet glidr_{nullptr};
  RangeCnn cnn_{nullptr};
  std::shared_ptr<DslrImpl> dslr_;
  std::shared_ptr<TopoAeImpl> topoae_;
  std::shared_ptr<MovesImpl> moves_;
};

}  // namespace glidr::model
