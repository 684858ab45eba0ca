#include "model/topoae.hpp"

#include "core/error.hpp"
#include "model/batchnorm.hpp"
#include "model/network.hpp"

namespace glidr::model {
namespace {

/// Linear, ReLU, BatchNorm on rows x [B, C] (DeepAE_64_128's hidden layer; BatchNorm over the
/// batch's scans, as model::BatchNorm takes [B, 1, C]).
class MlpBlockImpl : public torch::nn::Module {
 public:
  MlpBlockImpl(int in, int out)
      : linear(register_module("linear", torch::nn::Linear(in, out))),
        norm(register_module("norm", BatchNorm(BatchNormOptions(out)))) {}
  torch::Tensor forward(const torch::Tensor& x) {
    return norm->forward(torch::relu(linear->forward(x)).unsqueeze(1)).squeeze(1);
  }
  torch::nn::Linear linear;
  BatchNorm norm;
};
TORCH_MODULE(MlpBlock);

constexpr int kHidden[3] = {1000, 500, 250};

}  // namespace

TopoAeImpl::TopoAeImpl(const NetOptions& o) : options(o) {
  if (o.residual)
    throw Error(
        "a topological autoencoder reconstructs a scan from its 2-d code: --residual does not apply to --arch topoae");
  const int nodes = o.height * o.width, channels = o.return_head ? 4 : 3;
  encoder_ = torch::nn::Sequential();
  int in = 3 * nodes;
  for (int width : kHidden) {
    encoder_->push_back(MlpBlock(in, width));
    in = width;
  }
  encoder_->push_back(torch::nn::Linear(in, kTopoAeLatent));
  decoder_ = torch::nn::Sequential();
  in = kTopoAeLatent;
  for (int k = 2; k >= 0; --k) {
    decoder_->push_back(MlpBlock(in, kHidden[k]));
    in = kHidden[k];
  }
  decoder_->push_back(torch::nn::Linear(in, channels * nodes));
  register_module("encoder", encoder_);
  register_module("decoder", decoder_);
}

NetOutput TopoAeImpl::forward(const torch::Tensor& xyz, const torch::Tensor& valid) {
  return forward_coded(xyz, valid).output;
}

TopoAeImpl::Coded TopoAeImpl::forward_coded(const torch::Tensor& xyz, const torch::Tensor& valid) {
  const std::int64_t B = xyz.size(0), N = xyz.size(1);
  Coded out;
  const auto input = (xyz * valid.unsqueeze(-1).to(xyz.dtype())).reshape({B, 3 * N});
  out.code = encoder_->forward(input);
  const auto y = decoder_->forward(out.code).view({B, N, -1});  // [B, N, 3 or 4], node-major
  split_node_outputs(y, xyz, options, out.output);
  out.input = input.detach();
  return out;
}

namespace {

class TopoAeNetwork : public ModuleNetwork<TopoAe> {
 public:
  using ModuleNetwork::ModuleNetwork;
  LossTensors loss_tensors(const torch::Tensor& input, const LossTarget& target, const LossOptions& loss) override {
    const auto coded = net_->forward_coded(input, target.input_valid);
    auto t = model::loss_tensors(coded.output, target, loss);
    if (loss.lambda_latent > 0) t.topo_latent = latent_signature_loss(coded.code, coded.input);
    return t;
  }
};

}  // namespace

Architecture topoae_architecture() {
  Architecture a;
  a.name = "topoae";
  a.make = make_network<TopoAeNetwork>;
  a.decodes_a_code = true;
  a.latent_term = true;
  return a;
}

}  // namespace glidr::model
