#include "model/glidr_net.hpp"

#include <cmath>

#include "core/error.hpp"
#include "model/batchnorm.hpp"
#include "model/dslr.hpp"
#include "model/edge_ops.hpp"
#include "model/moves.hpp"
#include "model/topoae.hpp"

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

void add_conv_block(torch::nn::Sequential& seq, int in, int out, std::vector<std::int64_t> stride) {
  seq->push_back(torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(false)));
  seq->push_back(BatchNorm(BatchNormOptions(out)));
  seq->push_back(torch::nn::LeakyReLU(torch::nn::LeakyReLUOptions().negative_slope(0.2)));
}

void add_deconv_block(torch::nn::Sequential& seq, int in, int out, std::vector<std::int64_t> stride) {
  const std::vector<std::int64_t> output_padding = {stride[0] - 1, stride[1] - 1};
  seq->push_back(torch::nn::ConvTranspose2d(torch::nn::ConvTranspose2dOptions(in, out, 3)
                                                .stride(stride)
                                                .padding(1)
                                                .output_padding(output_padding)
                                                .bias(false)));
  seq->push_back(BatchNorm(BatchNormOptions(out)));
  seq->push_back(torch::nn::LeakyReLU(torch::nn::LeakyReLUOptions().negative_slope(0.2)));
}

int output_channels(const NetOptions& o) { return o.return_head ? 4 : 3; }

/// The decoder's [B, N, 3 or 4] into x, y, z (plus the input, when residual) and the return logit.
void split_outputs(const torch::Tensor& y, const torch::Tensor& xyz, const NetOptions& o, NetOutput& out) {
  out.xyz = y.slice(2, 0, 3);
  if (o.residual) out.xyz = out.xyz + xyz;
  if (o.return_head) out.return_logit = y.select(2, 3);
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
  split_outputs(decoder_->forward(features), xyz, options, out);  // [B, N, 3 or 4]
  return out;
}

RangeCnnImpl::RangeCnnImpl(const NetOptions& o) : options(o) {
  if (o.height % 4 != 0 || o.width % 8 != 0) throw Error("the CNN needs an image height divisible by 4 and width by 8");
  encoder_ = torch::nn::Sequential();
  add_conv_block(encoder_, 3, 32, {1, 1});
  add_conv_block(encoder_, 32, 64, {1, 2});
  add_conv_block(encoder_, 64, 128, {2, 2});
  add_conv_block(encoder_, 128, 256, {2, 2});
  decoder_ = torch::nn::Sequential();
  add_deconv_block(decoder_, 256, 128, {2, 2});
  add_deconv_block(decoder_, 128, 64, {2, 2});
  add_deconv_block(decoder_, 64, 32, {1, 2});
  decoder_->push_back(torch::nn::Conv2d(torch::nn::Conv2dOptions(32, output_channels(o), 3).padding(1)));
  register_module("encoder", encoder_);
  register_module("decoder", decoder_);
}

torch::Tensor node_image(const torch::Tensor& xyz, const torch::Tensor& valid, const NetOptions& o) {
  const auto zeroed = xyz * valid.unsqueeze(-1).to(xyz.dtype());
  return zeroed.view({xyz.size(0), o.height, o.width, 3}).permute({0, 3, 1, 2}).contiguous();
}

void split_image_outputs(const torch::Tensor& y, const torch::Tensor& xyz, const NetOptions& o, NetOutput& out) {
  split_outputs(y.permute({0, 2, 3, 1}).reshape({y.size(0), o.height * o.width, y.size(1)}), xyz, o, out);
}

NetOutput RangeCnnImpl::forward(const torch::Tensor& xyz, const torch::Tensor& valid) {
  NetOutput out;
  split_image_outputs(decoder_->forward(encoder_->forward(node_image(xyz, valid, options))), xyz, options, out);
  return out;
}

bool decodes_a_code(const NetOptions& o) { return o.arch == "dslr" || o.arch == "moves" || o.arch == "topoae"; }

Generator::Generator(const NetOptions& options) : options_(options) {
  if (options.arch == "glidr")
    glidr_ = GlidrNet(options);
  else if (options.arch == "cnn")
    cnn_ = RangeCnn(options);
  else if (options.arch == "dslr")
    dslr_ = std::make_shared<DslrImpl>(options);
  else if (options.arch == "topoae")
    topoae_ = std::make_shared<TopoAeImpl>(options);
  else if (options.arch == "moves")
    moves_ = std::make_shared<MovesImpl>(options);
  else
    throw Error("unknown architecture '" + options.arch + "' (known: glidr, cnn, dslr, moves, topoae)");
}

NetOutput Generator::forward(const torch::Tensor& xyz, const torch::Tensor& valid) {
  if (glidr_) return glidr_->forward(xyz, valid);
  if (dslr_) return dslr_->forward(xyz, valid);
  if (topoae_) return topoae_->forward(xyz, valid);
  if (moves_) return moves_->forward(xyz, valid);
  return cnn_->forward(xyz, valid);
}

void Generator::set_collective(std::shared_ptr<const Collective> collective) {
  if (!collective) collective = Collective::one_process();
  for (const auto& m : module()->modules(/*include_self=*/false)) {
    if (auto* e = m->as<EdgeConvImpl>()) e->collective = collective;
    if (auto* b = m->as<BatchNormImpl>()) b->collective = collective;
  }
}

std::shared_ptr<torch::nn::Module> Generator::module() const {
  if (glidr_) return glidr_.ptr();
  if (dslr_) return dslr_;
  if (topoae_) return topoae_;
  if (moves_) return moves_;
  return cnn_.ptr();
}

}  // namespace glidr::model
