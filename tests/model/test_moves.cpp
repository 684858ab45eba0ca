// MOVES (model/moves.hpp): shapes, its triplet loss against a naive one (value and central
// differences), and least-squares steps: a discriminator step lowers the discriminator's loss and
// leaves the encoder alone; the generator's loss reaches the encoder and decoder.
#include <torch/torch.h>

#include <cmath>

#include "core/error.hpp"
#include "model/moves.hpp"
#include "test_util.hpp"

namespace glidr::model {
namespace {

NetOptions moves_options() {
  NetOptions o;
  o.arch = "moves";
  return o;
}

/// A batch of dynamic scans far from their static ones (so that codes differ), with empty pixels.
std::pair<torch::Tensor, LossTarget> scans(std::int64_t B) {
  torch::manual_seed(5);
  LossTarget t;
  t.xyz = torch::randn({B, 2048, 3});
  t.static_valid = torch::rand({B, 2048}) > 0.2;
  t.input_valid = torch::rand({B, 2048}) > 0.1;
  t.both_valid = t.static_valid & t.input_valid;
  return {2.5 * t.xyz + 1.0, t};
}

TEST(Moves, TheDynamicScanGoesThroughTheCodeToNodeOutputs) {
  Moves net(moves_options());
  const auto [input, target] = scans(2);
  const auto out = net->forward(input, target.input_valid);
  EXPECT_EQ(out.xyz.sizes(), (std::vector<std::int64_t>{2, 2048, 3}));
  EXPECT_EQ(out.return_logit.sizes(), (std::vector<std::int64_t>{2, 2048}));
  auto residual = moves_options();
  residual.residual = true;
  EXPECT_ERROR_MENTIONS(Moves{residual}, "--residual");
  EXPECT_EQ(net->generator_parameters().size(), net->encoder->parameters().size() + net->decoder->parameters().size());
}

TEST(Moves, TheTripletLossIsTheNaiveCosineMarginLossWithItsGradient) {
  torch::manual_seed(6);
  auto a = torch::randn({5, 7}, torch::kDouble).requires_grad_(true);
  const auto p = torch::randn({5, 7}, torch::kDouble), n = torch::randn({5, 7}, torch::kDouble);
  auto naive = [&](const torch::Tensor& anchor) {
    double sum = 0;
    for (std::int64_t i = 0; i < 5; ++i) {
      auto cosine = [&](const torch::Tensor& x, const torch::Tensor& y) {
        return (x[i] * y[i]).sum().item<double>() / (x[i].norm().item<double>() * y[i].norm().item<double>());
      };
      sum += std::max(0.0, (1 - cosine(anchor, p)) - (1 - cosine(anchor, n)) + 0.3);
    }
    return sum / 5;
  };
  const auto loss = cosine_triplet_loss(a, p, n, 0.3);
  EXPECT_NEAR(loss.item<double>(), naive(a.detach()), 1e-12);
  loss.backward();
  torch::NoGradGuard no_grad;
  const auto x = a.detach().clone();
  for (std::int64_t i = 0; i < 35; i += 4) {
    auto up = x.clone(), down = x.clone();
    up.view(-1)[i] += 1e-6;
    down.view(-1)[i] -= 1e-6;
    EXPECT_NEAR(a.grad().view(-1)[i].item<double>(), (naive(up) - naive(down)) / 2e-6, 1e-6) << i;
  }
}

TEST(Moves, ADiscriminatorStepLowersItsLossAndLeavesTheEncoderAlone) {
  torch::manual_seed(8);  // the network's initial weights
  Moves net(moves_options());
  net->train();
  const auto [input, target] = scans(4);
  torch::optim::Adam adam(net->discriminator->parameters(), torch::optim::AdamOptions(1e-2));
  const double before = moves_discriminator_loss(net, input, target).adversarial;
  for (int step = 0; step < 30; ++step) {
    adam.zero_grad();
    moves_discriminator_loss(net, input, target).total.backward();
    adam.step();
  }
  EXPECT_LT(moves_discriminator_loss(net, input, target).adversarial, before - 0.05);
  for (const auto& p : net->encoder->parameters()) EXPECT_FALSE(p.grad().defined());
  const auto g = moves_generator_loss(net, input, target, LossOptions{});
  g.total.backward();
  EXPECT_GT(g.contrastive, 0);
  EXPECT_GT(g.adversarial, 0);
  for (const auto& p : net->generator_parameters()) EXPECT_TRUE(p.grad().defined());
  // The adversarial scale weighs the generator's adversarial term alone (MOVES' own weight is 1).
  torch::NoGradGuard no_grad;
  net->eval();
  LossOptions scaled;
  scaled.adversarial_scale = 0;
  const auto none = moves_generator_loss(net, input, target, scaled);
  scaled.adversarial_scale = 3;
  const auto three = moves_generator_loss(net, input, target, scaled);
  EXPECT_EQ(three.adversarial, none.adversarial);
  EXPECT_NEAR(three.total.item<double>() - none.total.item<double>(), 3 * none.adversarial, 1e-4);
}

}  // namespace
}  // namespace glidr::model
