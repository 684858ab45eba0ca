#include "model/glidr_net.hpp"

#include <cmath>

#include "core/error.hpp"
#include "model/batchnorm.hpp"
#include "model/edge_ops.hpp"
#include "model/network.hpp"

namespace glidr::model {
namespace {

/// A per-node linear map (the decoder's 1-D convolutions) on the TBB pool, with the parameter
/// names and initialisation of torch::nn::Linear.
class NodeLinearImpl : public torch::nn::Module {
 public:
  NodeLinearImpl(int in, int out, bool with_bias) {
    weight = register_parameter("weight", torch::empty({out, in}));
    torch::nn::init::kaiming_uniform_(weight, std::sqrt(5.0));
    if (with_bias) {
      bias = register_parameter("bias", torch::empty({out}));
      torch::nn::init::uniform_(bias, -1.0 / std::sqrt(double(in)), 1.0 / std::sqrt(double(in)));
    }
  }
  torch::Tensor forward(const torch::Tensor& x) {
    const auto y = parallel_linear(x, weight);
    return bias.defined() ? y + bias : y;
  }
  torch::Tensor weight, bias;
};
TORCH_MODULE(NodeLinear);

/// Linear (no bias) + BatchNorm + LeakyReLU(0.2) on [B, N, C] node features.
void add_node_block(torch::nn::Sequential& seq, int in, int out) {
  seq->push_back(NodeLinear(in, out, false));
  seq->push_back(BatchNorm(BatchNormOptions(out)));
  seq->push_back(torch::nn::LeakyReLU(torch::nn::LeakyReLUOptions().negative_slope(0.2)));
}

}  // namespace

GlidrNetImpl::GlidrNetImpl(const NetOptions& o) : options(o) {
  if (o.widths.size() != 4) throw Error("GlidrNet needs four EdgeConv widths");
  int in = 3;
  for (std::size_t l = 0; l < o.widths.size(); ++l) {
    layers_.push_back(
        register_module("edgeconv" + std::to_string(l + 1), EdgeConv(EdgeConvOptions(in, o.widths[l]).k(o.k))));
    in = o.widths[l];
  }
  decoder_ = torch::nn::Sequential();
  for (int hidden : o.decoder) {
    add_node_block(decoder_, in, hidden);
    in = hidden;
  }
  decoder_->push_back(NodeLinear(in, output_channels(o), true));
  register_module("decoder", decoder_);
}

NetOutput GlidrNetImpl::forward(const torch::Tensor& xyz, const torch::Tensor& valid) {
  // (A batch of no scan, a rank's empty part of a global batch, has no scan to run alone.)
  if (is_training() || torch::GradMode::is_enabled() || xyz.size(0) == 0) return forward_all_nodes(xyz, valid);
  const auto keep = valid.to(torch::kBool);
  const std::int64_t B = xyz.size(0), N = xyz.size(1);
  NetOutput out;
  // Each output of scan b's part (rows: its nodes) into the whole batch's (zeros elsewhere).
  auto place = [&](std::int64_t b, const NetOutput& part, const torch::Tensor& nodes) {
    for (auto [whole, piece] : {std::pair{&out.xyz, &part.xyz},
                                {&out.return_logit, &part.return_logit},
                                {&out.embedding_64, &part.embedding_64},
                                {&out.embedding_128, &part.embedding_128},
                                {&out.embedding_512, &part.embedding_512}}) {
      if (!piece->defined()) continue;
      if (!whole->defined()) {
        auto sizes = piece->sizes().vec();
        sizes[0] = B;
        sizes[1] = N;
        *whole = torch::zeros(sizes, piece->options());
      }
      if (nodes.defined())
        (*whole)[b].index_copy_(0, nodes, (*piece)[0]);
      else
        (*whole)[b].copy_((*piece)[0]);
    }
  };
  for (std::int64_t b = 0; b < B; ++b) {
    const auto nodes = keep[b].nonzero().squeeze(1);  // [M] the valid nodes
    if (nodes.size(0) < options.k) {                  // then invalid nodes are neighbours too: the whole scan
      place(b, forward_all_nodes(xyz.slice(0, b, b + 1), valid.slice(0, b, b + 1)), {});
      continue;
    }
    place(b,
          forward_all_nodes(xyz[b].index_select(0, nodes).unsqueeze(0), torch::ones({1, nodes.size(0)}, torch::kBool)),
          nodes);
  }
  return out;
}

NetOutput GlidrNetImpl::forward_all_nodes(const torch::Tensor& xyz, const torch::Tensor& valid) {
  NetOutput out;
  auto features = xyz;
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    features = layers_[l]->forward(features, valid);
    if (l == 0) out.embedding_64 = features;
    if (l == 1) out.embedding_128 = features;
    if (l == 3) out.embedding_512 = features;
  }
  split_node_outputs(decoder_->forward(features), xyz, options, out);  // [B, N, 3 or 4]
  return out;
}

Architecture glidr_architecture() {
  Architecture a;
  a.name = "glidr";
  a.make = make_network<ModuleNetwork<GlidrNet>>;
  return a;
}

}  // namespace glidr::model
