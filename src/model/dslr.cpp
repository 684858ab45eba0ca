#include "model/dslr.hpp"

#include <algorithm>
#include <array>

#include "core/error.hpp"
#include "model/batchnorm.hpp"
#include "model/network.hpp"

namespace glidr::model {
namespace {

constexpr int kLayers = 6;
constexpr std::array<int, kLayers> kChannels = {64, 128, 128, 256, 256, 512};
constexpr std::array<bool, kLayers> kBatchNorm = {false, false, true, false, true, true};
constexpr int kCodeWidth = 4;  // the image left before the code's convolution: 1 x 4

/// Each encoder layer's stride (height, width): 2 while that side is above 1 (height) or 4
/// (width), else 1; the image must come down to 1 x 4 in the six layers.
std::array<std::array<std::int64_t, 2>, kLayers> layer_strides(const NetOptions& o) {
  std::array<std::array<std::int64_t, 2>, kLayers> strides{};
  int h = o.height, w = o.width;
  for (int l = 0; l < kLayers; ++l) {
    strides[l] = {h > 1 ? 2 : 1, w > kCodeWidth ? 2 : 1};
    if ((h > 1 && h % 2) || (w > kCodeWidth && w % 2)) break;
    h /= int(strides[l][0]);
    w /= int(strides[l][1]);
  }
  if (h != 1 || w != kCodeWidth) {
    throw Error(
        "DSLR needs an image that halves to 1 x 4 in six layers (height a power of two up to 64, width 4 times one up "
        "to "
        "256); got " +
        std::to_string(o.height) + " x " + std::to_string(o.width));
  }
  return strides;
}

/// A stride-2 side has a 4-wide kernel (it halves exactly), a stride-1 side a 3-wide one (it keeps
/// its size); padding 1 on both.
std::vector<std::int64_t> kernel(const std::array<std::int64_t, 2>& stride) {
  return {stride[0] == 2 ? 4 : 3, stride[1] == 2 ? 4 : 3};
}

/// The code's weights_init: convolutions N(0, 0.02), BatchNorm scale N(1, 0.02) and shift 0.
void dcgan_init(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  for (const auto& m : module.modules(/*include_self=*/false)) {
    if (auto* c = m->as<torch::nn::Conv2dImpl>()) c->weight.normal_(0, 0.02);
    if (auto* c = m->as<torch::nn::ConvTranspose2dImpl>()) c->weight.normal_(0, 0.02);
    if (auto* b = m->as<BatchNormImpl>()) {
      b->weight.normal_(1, 0.02);
      b->bias.zero_();
    }
  }
}

class DslrNetwork : public ModuleNetwork<Dslr> {
 public:
  using ModuleNetwork::ModuleNetwork;
  void begin_stage(int stage) override { net_->begin_stage(stage); }
  StageOptimisers optimisers(int stage, const AdamSettings& /*run*/) override {
    struct Settings {
      double lr, beta1, weight_decay;
    };
    constexpr Settings kStages[3] = {{1e-3, 0.9, 0}, {6e-4, 0.1, 1e-5}, {1e-3, 0.1, 1e-5}};
    if (stage < 1 || stage > 3) throw Error("DSLR has training stages 1 to 3, not " + std::to_string(stage));
    const Settings& s = kStages[stage - 1];
    StageOptimisers out;
    out.network = std::make_unique<torch::optim::Adam>(
        net_->stage_parameters(stage),
        torch::optim::AdamOptions(s.lr).betas({s.beta1, 0.999}).weight_decay(s.weight_decay));
    out.scheduled = false;
    return out;
  }
  LossTerms training_loss(const torch::Tensor& input, const LossTarget& target, const LossOptions& loss,
                          int stage) override {
    return dslr_loss(net_, input, target, stage, loss);
  }
  /// The discriminator, and from stage 3 on the static encoder (forward runs E_d then).
  std::vector<std::string> training_only_modules() const override {
    if (net_->stage() >= 3) return {"discriminator", "encoder_static"};
    return {"discriminator"};
  }
};

}  // namespace

DslrEncoderImpl::DslrEncoderImpl(const NetOptions& o) : options_(o) {
  const auto strides = layer_strides(o);
  layers_ = torch::nn::Sequential();
  int in = input_channels(o);
  for (int l = 0; l < kLayers; ++l) {
    const std::vector<std::int64_t> stride = {strides[l][0], strides[l][1]};
    layers_->push_back(torch::nn::Conv2d(
        torch::nn::Conv2dOptions(in, kChannels[l], kernel(strides[l])).stride(stride).padding(1).bias(false)));
    if (kBatchNorm[l]) layers_->push_back(BatchNorm(BatchNormOptions(kChannels[l])));
    layers_->push_back(torch::nn::LeakyReLU(torch::nn::LeakyReLUOptions().negative_slope(0.2)));
    in = kChannels[l];
  }
  layers_->push_back(torch::nn::Conv2d(torch::nn::Conv2dOptions(in, kDslrLatent, {1, kCodeWidth}).bias(false)));
  register_module("layers", layers_);
  dcgan_init(*this);
}

torch::Tensor DslrEncoderImpl::forward(const torch::Tensor& xyz, const torch::Tensor& valid) {
  return layers_->forward(nodes_as_image(xyz, valid, options_)).flatten(1);
}

DslrDecoderImpl::DslrDecoderImpl(const NetOptions& o) : options_(o) {
  const auto strides = layer_strides(o);
  layers_ = torch::nn::Sequential();
  auto block = [&](int out) {
    layers_->push_back(BatchNorm(BatchNormOptions(out)));
    layers_->push_back(torch::nn::ReLU());
    return out;
  };
  layers_->push_back(torch::nn::ConvTranspose2d(
      torch::nn::ConvTranspose2dOptions(kDslrLatent, kChannels[kLayers - 1], {1, kCodeWidth}).bias(false)));
  int in = block(kChannels[kLayers - 1]);
  for (int l = kLayers - 1; l >= 0; --l) {  // each encoder layer undone, the last first
    const int out = l > 0 ? kChannels[l - 1] : output_channels(o);
    const std::vector<std::int64_t> stride = {strides[l][0], strides[l][1]};
    layers_->push_back(torch::nn::ConvTranspose2d(
        torch::nn::ConvTranspose2dOptions(in, out, kernel(strides[l])).stride(stride).padding(1).bias(false)));
    if (l > 0) in = block(out);
  }
  register_module("layers", layers_);
  dcgan_init(*this);
}

NetOutput DslrDecoderImpl::forward(const torch::Tensor& code) {
  NetOutput out;
  split_image_outputs(layers_->forward(code.view({code.size(0), kDslrLatent, 1, 1})), torch::Tensor(), options_, out);
  return out;
}

LatentDiscriminatorImpl::LatentDiscriminatorImpl() {
  layers_ = torch::nn::Sequential();
  int in = 2 * kDslrLatent;
  for (int out : {160, 80, 40, 20}) {
    layers_->push_back(torch::nn::Linear(in, out));
    layers_->push_back(torch::nn::Sigmoid());
    in = out;
  }
  layers_->push_back(torch::nn::Linear(in, 1));
  register_module("layers", layers_);
}

torch::Tensor LatentDiscriminatorImpl::forward(const torch::Tensor& a, const torch::Tensor& b) {
  return layers_->forward(torch::cat({a, b}, 1)).squeeze(1);
}

DslrImpl::DslrImpl(const NetOptions& o) : options(o) {
  if (o.residual) throw Error("DSLR reconstructs a scan from its 160-d code: --residual does not apply to --arch dslr");
  encoder_static = register_module("encoder_static", DslrEncoder(o));
  encoder_dynamic = register_module("encoder_dynamic", DslrEncoder(o));
  decoder = register_module("decoder", DslrDecoder(o));
  discriminator = register_module("discriminator", LatentDiscriminator());
  stage_ = register_buffer("stage", torch::zeros({}, torch::kInt64));
}

NetOutput DslrImpl::forward(const torch::Tensor& xyz, const torch::Tensor& valid) {
  return decoder->forward((stage() >= 3 ? encoder_dynamic : encoder_static)->forward(xyz, valid));
}

int DslrImpl::stage() const { return int(stage_.item<std::int64_t>()); }

std::vector<torch::Tensor> DslrImpl::stage_parameters(int stage) {
  std::vector<torch::Tensor> out;
  auto add = [&](torch::nn::Module& m) {
    for (const auto& p : m.parameters()) out.push_back(p);
  };
  if (stage == 3) {
    add(*encoder_dynamic);
    return out;
  }
  add(*encoder_static);
  add(*decoder);
  if (stage == 2) add(*discriminator);
  return out;
}

void DslrImpl::begin_stage(int stage) {
  if (stage < 1 || stage > 3) throw Error("DSLR has training stages 1 to 3, not " + std::to_string(stage));
  torch::NoGradGuard no_grad;
  if (stage == 3 && this->stage() < 3) {  // E_d starts as E_s (adversarial_training.py loads both from stage 2)
    const auto from = encoder_static->named_parameters(), to = encoder_dynamic->named_parameters();
    for (const auto& p : from) to[p.key()].copy_(p.value());
    const auto from_buffers = encoder_static->named_buffers(), to_buffers = encoder_dynamic->named_buffers();
    for (const auto& b : from_buffers) to_buffers[b.key()].copy_(b.value());
  }
  stage_.fill_(stage);
  for (auto& p : parameters()) p.requires_grad_(false);
  for (auto& p : stage_parameters(stage)) p.requires_grad_(true);
  train(is_training());
}

void DslrImpl::train(bool on) {
  torch::nn::Module::train(on);
  if (on && stage() == 3) {
    encoder_static->eval();
    decoder->eval();
    discriminator->eval();
  }
}

LossTerms dslr_loss(Dslr& net, const torch::Tensor& input, const LossTarget& target, int stage, const LossOptions& loss,
                    const DslrLossOptions& options) {
  if (!target.static_valid.defined()) throw Error("dslr_loss: the target has no static_valid mask");
  LossOptions reconstruction = loss;
  reconstruction.topology = Topology::None;
  const auto bce = [](const torch::Tensor& logit, double label) {
    return torch::binary_cross_entropy_with_logits(logit, torch::full_like(logit, label));
  };
  // A scan reconstructing itself (stages 1-2): its returns are its nodes and its target.
  const auto itself = [&](const torch::Tensor& code, const torch::Tensor& xyz, const torch::Tensor& valid) {
    return loss_tensors(net->decoder->forward(code), LossTarget{xyz, valid, valid, {}, {}, {}}, reconstruction);
  };
  LossTensors rec;
  torch::Tensor adversarial;
  if (stage == 1) {
    rec = itself(net->encoder_static->forward(target.xyz, target.static_valid), target.xyz, target.static_valid);
  } else if (stage == 2) {
    // The anchors s1 are the batch's static scans rolled by one: the same set of scans, so their
    // codes and reconstructions are the pair's own, rolled (BatchNorm sees the same batch).
    const auto code_static = net->encoder_static->forward(target.xyz, target.static_valid);
    const auto code_dynamic = net->encoder_static->forward(input, target.input_valid);
    const auto anchor = code_static.roll(1, 0);
    const auto s = itself(code_static, target.xyz, target.static_valid),
               d = itself(code_dynamic, input, target.input_valid);
    rec.l1 = (2 * s.l1 + d.l1) / 3;  // s1, s2 and d2 each reconstructing itself
    if (s.return_bce.defined()) rec.return_bce = (2 * s.return_bce + d.return_bce) / 3;
    adversarial = 0.5 * (bce(net->discriminator->forward(anchor, code_static), 1) +
                         bce(net->discriminator->forward(anchor, code_dynamic), 0));
  } else if (stage == 3) {
    torch::Tensor anchor;
    {
      torch::NoGradGuard no_grad;  // E_s is frozen
      anchor = net->encoder_static->forward(target.xyz, target.static_valid).roll(1, 0);
    }
    const auto code_dynamic = net->encoder_dynamic->forward(input, target.input_valid);
    rec = loss_tensors(net->decoder->forward(code_dynamic), target, reconstruction);
    adversarial = bce(net->discriminator->forward(anchor, code_dynamic), 1);
  } else {
    throw Error("DSLR has training stages 1 to 3, not " + std::to_string(stage));
  }
  LossTerms terms = weighted_terms(rec, reconstruction);
  if (adversarial.defined()) {
    terms.total = terms.total + loss.adversarial_scale * options.lambda_adv * adversarial;
    terms.adversarial = adversarial.item<double>();
  }
  return terms;
}

std::vector<int> dslr_stage_epochs(int epochs) {
  const int second = std::max(1, epochs / 6), first = std::max(1, (epochs - second) / 2);
  return {first, second, epochs - first - second};
}

Architecture dslr_architecture() {
  Architecture a;
  a.name = "dslr";
  a.make = make_network<DslrNetwork>;
  a.decodes_a_code = true;
  a.reads_a_range_image = true;
  a.own_adam = true;
  a.stages = 3;
  a.stage_epochs = dslr_stage_epochs;
  return a;
}

}  // namespace glidr::model
