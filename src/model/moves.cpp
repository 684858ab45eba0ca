#include "model/moves.hpp"

#include "core/error.hpp"
#include "model/network.hpp"

namespace glidr::model {

MovesImpl::MovesImpl(const NetOptions& o) : options(o) {
  if (o.residual)
    throw Error("MOVES reconstructs a scan from its 160-d code: --residual does not apply to --arch moves");
  encoder = register_module("encoder", DslrEncoder(o));
  decoder = register_module("decoder", DslrDecoder(o));
  discriminator = register_module("discriminator", LatentDiscriminator());
}

NetOutput MovesImpl::forward(const torch::Tensor& xyz, const torch::Tensor& valid) {
  return decoder->forward(encoder->forward(xyz, valid));
}

std::vector<torch::Tensor> MovesImpl::generator_parameters() {
  auto out = encoder->parameters();
  for (const auto& p : decoder->parameters()) out.push_back(p);
  return out;
}

torch::Tensor cosine_triplet_loss(const torch::Tensor& anchor, const torch::Tensor& positive,
                                  const torch::Tensor& negative, double margin) {
  const auto distance = [](const torch::Tensor& a, const torch::Tensor& b) {
    return 1 - torch::cosine_similarity(a, b, /*dim=*/1, /*eps=*/1e-8);
  };
  return (distance(anchor, positive) - distance(anchor, negative) + margin).clamp_min(0).mean();
}

namespace {

/// The batch's codes: the pairs' static s_i and dynamic d_i, and s' (the next pair's static).
struct Codes {
  torch::Tensor static_code, dynamic_code, other_static;
};

Codes encode(Moves& net, const torch::Tensor& input, const LossTarget& target) {
  if (!target.static_valid.defined()) throw Error("MOVES: the target has no static_valid mask");
  Codes c;
  c.static_code = net->encoder->forward(target.xyz, target.static_valid);
  c.dynamic_code = net->encoder->forward(input, target.input_valid);
  c.other_static = c.static_code.roll(1, 0);  // the same scans as a batch: BatchNorm sees the same set
  return c;
}

/// D's probability that (a, b) is a static pair: the code's sigmoid after its last layer.
torch::Tensor probability(Moves& net, const torch::Tensor& a, const torch::Tensor& b) {
  return torch::sigmoid(net->discriminator->forward(a, b));
}

}  // namespace

LossTerms moves_discriminator_loss(Moves& net, const torch::Tensor& input, const LossTarget& target) {
  Codes c;
  {
    torch::NoGradGuard no_grad;
    c = encode(net, input, target);
  }
  const auto real = probability(net, c.static_code, c.other_static),
             fake = probability(net, c.dynamic_code, c.other_static);
  LossTerms terms;
  terms.total = 0.5 * ((real - 1).pow(2).mean() + fake.pow(2).mean());
  terms.adversarial = terms.total.item<double>();
  return terms;
}

LossTerms moves_generator_loss(Moves& net, const torch::Tensor& input, const LossTarget& target,
                               const LossOptions& loss, const MovesLossOptions& options) {
  const Codes c = encode(net, input, target);
  LossOptions reconstruction = loss;
  reconstruction.topology = Topology::None;
  const auto rec = loss_tensors(net->decoder->forward(c.dynamic_code), target, reconstruction);
  const auto adversarial = (probability(net, c.dynamic_code, c.other_static) - 1).pow(2).mean();
  const auto contrastive = cosine_triplet_loss(c.static_code, c.other_static, c.dynamic_code, options.margin);
  LossTerms terms = weighted_terms(rec, reconstruction);
  terms.total = terms.total + loss.adversarial_scale * adversarial + options.lambda_contrastive * contrastive;
  terms.adversarial = adversarial.item<double>();
  terms.contrastive = contrastive.item<double>();
  return terms;
}

namespace {

std::unique_ptr<torch::optim::Adam> moves_adam(const std::vector<torch::Tensor>& parameters) {
  return std::make_unique<torch::optim::Adam>(parameters, torch::optim::AdamOptions(1e-4).betas({0.5, 0.999}));
}

class MovesNetwork : public ModuleNetwork<Moves> {
 public:
  using ModuleNetwork::ModuleNetwork;
  StageOptimisers optimisers(int /*stage*/, const AdamSettings& /*run*/) override {
    StageOptimisers out;
    out.network = moves_adam(net_->generator_parameters());
    out.critic = moves_adam(net_->discriminator->parameters());
    out.scheduled = false;
    return out;
  }
  LossTerms training_loss(const torch::Tensor& input, const LossTarget& target, const LossOptions& loss,
                          int /*stage*/) override {
    return moves_generator_loss(net_, input, target, loss);
  }
  LossTerms critic_loss(const torch::Tensor& input, const LossTarget& target) override {
    return moves_discriminator_loss(net_, input, target);
  }
  std::vector<std::string> training_only_modules() const override { return {"discriminator"}; }
};

}  // namespace

Architecture moves_architecture() {
  Architecture a;
  a.name = "moves";
  a.make = make_network<MovesNetwork>;
  a.decodes_a_code = true;
  a.reads_a_range_image = true;
  a.own_adam = true;
  return a;
}

}  // namespace glidr::model
