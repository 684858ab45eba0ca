// DSLR (model/dslr.hpp): shapes at the sparse and dense images, the stage mechanics (which modules
// train, E_d copied from E_s, frozen BatchNorm), gradients of each stage's loss against central
// differences in double precision, and steps that move the discriminator's and the dynamic
// encoder's adversarial terms the way each is meant to go.
#include <torch/torch.h>

#include "core/error.hpp"
#include "model/checkpoint.hpp"
#include "model/dslr.hpp"
#include "test_util.hpp"

namespace glidr::model {
namespace {

NetOptions dslr_options(int height = 16, int width = 128) {
  NetOptions o;
  o.arch = "dslr";
  o.height = height;
  o.width = width;
  return o;
}

/// A batch of B random scans (dynamic input, static target) with some empty pixels.
struct Scans {
  torch::Tensor input;
  LossTarget target;
};

Scans random_scans(std::int64_t B, const NetOptions& o, torch::Dtype dtype = torch::kFloat32) {
  torch::manual_seed(3);
  const std::int64_t N = std::int64_t(o.height) * o.width;
  Scans s;
  s.target.xyz = torch::randn({B, N, 3}, dtype);
  s.input = s.target.xyz + 0.3 * torch::randn({B, N, 3}, dtype);
  s.target.static_valid = torch::rand({B, N}) > 0.2;
  s.target.input_valid = torch::rand({B, N}) > 0.1;
  s.target.both_valid = s.target.static_valid & s.target.input_valid;
  return s;
}

TEST(Dslr, SparseAndDenseImagesGiveNodeOutputsFromA160DCode) {
  for (auto [height, width] : {std::pair{16, 128}, {64, 128}, {64, 1024 / 4}}) {
    const auto o = dslr_options(height, width);
    Dslr net(o);
    const auto s = random_scans(2, o);
    const auto code = net->encoder_static->forward(s.input, s.target.input_valid);
    EXPECT_EQ(code.sizes(), (std::vector<std::int64_t>{2, kDslrLatent})) << height << " x " << width;
    const auto out = net->forward(s.input, s.target.input_valid);
    EXPECT_EQ(out.xyz.sizes(), (std::vector<std::int64_t>{2, std::int64_t(height) * width, 3}));
    EXPECT_EQ(out.return_logit.sizes(), (std::vector<std::int64_t>{2, std::int64_t(height) * width}));
    EXPECT_FALSE(out.embedding_128.defined());
  }
  EXPECT_EQ(Generator(dslr_options())
                .forward(random_scans(1, dslr_options()).input, torch::ones({1, 2048}, torch::kBool))
                .xyz.size(1),
            2048);
  EXPECT_ERROR_MENTIONS(Dslr(dslr_options(12, 128)), "1 x 4", "12 x 128");
  EXPECT_ERROR_MENTIONS(Dslr(dslr_options(16, 2048)), "six layers");
  auto residual = dslr_options();
  residual.residual = true;
  EXPECT_ERROR_MENTIONS(Dslr{residual}, "--residual");
}

TEST(Dslr, EmptyPixelsDoNotReachTheCode) {
  for (const char* input : {"xyz", "filled-polar"}) {
    auto o = dslr_options();
    o.input = input;
    Dslr net(o);
    net->eval();
    auto s = random_scans(1, o);
    auto changed = s.input.clone();
    const auto empty = ~s.target.input_valid;
    changed.index_put_({empty}, 1e3);
    torch::NoGradGuard no_grad;
    const auto code = net->encoder_static->forward(s.input, s.target.input_valid);
    EXPECT_EQ(code.sizes(), (std::vector<std::int64_t>{1, kDslrLatent})) << input;
    EXPECT_TRUE(torch::equal(code, net->encoder_static->forward(changed, s.target.input_valid))) << input;
  }
}

TEST(Dslr, EachStageTrainsItsOwnModulesAndStageThreeStartsEdFromEs) {
  const auto o = dslr_options();
  Dslr net(o);
  auto trainable = [&](torch::nn::Module& m) {
    bool all = true, none = true;
    for (const auto& p : m.parameters()) (p.requires_grad() ? none : all) = false;
    return all ? 1 : none ? 0 : -1;
  };
  net->begin_stage(1);
  EXPECT_EQ(trainable(*net->encoder_static), 1);
  EXPECT_EQ(trainable(*net->decoder), 1);
  EXPECT_EQ(trainable(*net->discriminator), 0);
  EXPECT_EQ(trainable(*net->encoder_dynamic), 0);
  net->begin_stage(2);
  EXPECT_EQ(trainable(*net->discriminator), 1);
  EXPECT_EQ(net->stage_parameters(2).size(), net->stage_parameters(1).size() + net->discriminator->parameters().size());
  {
    torch::NoGradGuard no_grad;
    for (auto& p : net->encoder_static->parameters()) p.add_(0.01);  // stage 1-2 training, as it were
  }
  net->begin_stage(3);
  EXPECT_EQ(net->stage(), 3);
  EXPECT_EQ(trainable(*net->encoder_dynamic), 1);
  EXPECT_EQ(trainable(*net->encoder_static), 0);
  EXPECT_EQ(trainable(*net->decoder), 0);
  EXPECT_EQ(trainable(*net->discriminator), 0);
  const auto from = net->encoder_static->named_parameters(), to = net->encoder_dynamic->named_parameters();
  for (const auto& p : from) EXPECT_TRUE(torch::equal(p.value(), to[p.key()])) << p.key();
  // Entering stage 3 again (a resumed run) keeps E_d's own training.
  {
    torch::NoGradGuard no_grad;
    for (auto& p : net->encoder_dynamic->parameters()) p.add_(0.01);
  }
  net->begin_stage(3);
  EXPECT_FALSE(torch::equal(from[from.keys()[0]], to[from.keys()[0]]));
  net->train();
  EXPECT_TRUE(net->encoder_dynamic->is_training());
  EXPECT_FALSE(net->encoder_static->is_training());
  EXPECT_FALSE(net->decoder->is_training());
  EXPECT_THROW(net->begin_stage(4), glidr::Error);
}

TEST(Dslr, TheStageBufferTravelsWithTheCheckpoint) {
  test::TempDir dir;
  Generator net(dslr_options());
  net.network().begin_stage(3);
  CheckpointMeta meta;
  meta.config = {{"net", to_json(net.options())}};
  save_checkpoint(dir / "dslr.pt", net, nullptr, meta);
  auto loaded = load_generator(dir / "dslr.pt");
  const auto dslr = std::dynamic_pointer_cast<DslrImpl>(loaded.module());
  ASSERT_TRUE(dslr);
  EXPECT_EQ(dslr->stage(), 3);
  const auto s = random_scans(1, dslr_options());
  torch::NoGradGuard no_grad;
  net.module()->eval();
  EXPECT_TRUE(
      torch::equal(net.forward(s.input, s.target.input_valid).xyz, loaded.forward(s.input, s.target.input_valid).xyz));
}

/// d loss / d p[index] by central differences of `loss` (double precision).
double central_difference(torch::Tensor p, std::int64_t index, const std::function<double()>& loss, double eps = 1e-6) {
  torch::NoGradGuard no_grad;
  auto flat = p.view(-1);
  const double x = flat[index].item<double>();
  flat[index].fill_(x + eps);
  const double up = loss();
  flat[index].fill_(x - eps);
  const double down = loss();
  flat[index].fill_(x);
  return (up - down) / (2 * eps);
}

TEST(Dslr, EachStagesLossHasTheGradientOfItsCentralDifferences) {
  const auto o = dslr_options();
  Dslr net(o);
  net->to(torch::kDouble);
  net->eval();  // running statistics: the loss a function of the weights alone
  const auto s = random_scans(3, o, torch::kDouble);
  const LossOptions loss;
  for (int stage : {1, 2, 3}) {
    net->begin_stage(stage);
    net->eval();
    std::vector<std::pair<std::string, torch::Tensor>> probes = {
        {"decoder", net->decoder->parameters().back()}, {"encoder_static", net->encoder_static->parameters()[2]}};
    if (stage == 2) probes.push_back({"discriminator", net->discriminator->parameters()[0]});
    if (stage == 3) probes = {{"encoder_dynamic", net->encoder_dynamic->parameters()[1]}};
    for (const auto& p : net->parameters()) p.mutable_grad() = torch::Tensor();
    dslr_loss(net, s.input, s.target, stage, loss).total.backward();
    for (const auto& [name, p] : probes) {
      ASSERT_TRUE(p.grad().defined()) << "stage " << stage << " " << name;
      for (std::int64_t index : {std::int64_t(0), p.numel() / 2, p.numel() - 1}) {
        const double numeric = central_difference(
            p, index, [&] { return dslr_loss(net, s.input, s.target, stage, loss).total.item<double>(); });
        const double analytic = p.grad().view(-1)[index].item<double>();
        EXPECT_NEAR(analytic, numeric, 1e-5 * std::max(1.0, std::abs(numeric)))
            << "stage " << stage << " " << name << "[" << index << "]";
      }
    }
    if (stage == 3) {  // the frozen modules get no gradient
      for (const auto& p : net->decoder->parameters()) EXPECT_FALSE(p.grad().defined());
      for (const auto& p : net->discriminator->parameters()) EXPECT_FALSE(p.grad().defined());
    }
  }
}

TEST(Dslr, DiscriminatorStepsLowerItsLossAndEncoderStepsFoolIt) {
  const auto o = dslr_options();
  auto s = random_scans(4, o);
  s.input = 2.5 * s.target.xyz + 1.0;  // dynamic scans far from their static ones: codes D can tell apart
  LossOptions no_return;
  no_return.lambda_return = 0;
  // Adam steps along the adversarial term alone (the total's gradient minus the reconstruction's),
  // in training mode (a fresh encoder's codes are near zero before BatchNorm's batch statistics).
  auto steps_on_adversarial = [&](Dslr& net, int stage, const std::vector<torch::Tensor>& parameters, int steps) {
    net->train();
    auto value = [&] { return dslr_loss(net, s.input, s.target, stage, no_return, {1.0}).adversarial; };
    const double before = value();
    torch::optim::Adam adam(parameters, torch::optim::AdamOptions(1e-2));
    for (int step = 0; step < steps; ++step) {
      adam.zero_grad();
      const auto with = dslr_loss(net, s.input, s.target, stage, no_return, {1.0});
      const auto without = dslr_loss(net, s.input, s.target, stage, no_return, {0.0});
      (with.total - without.total).backward();
      adam.step();
    }
    return std::pair{before, value()};
  };
  Dslr net(o);
  net->begin_stage(2);
  const auto [d_before, d_after] = steps_on_adversarial(net, 2, net->discriminator->parameters(), 30);
  EXPECT_LT(d_after, 0.5) << "L_D from " << d_before << ": ln 2 = 0.693 is a discriminator that cannot tell";
  net->begin_stage(3);
  const auto [g_before, g_after] = steps_on_adversarial(net, 3, net->encoder_dynamic->parameters(), 5);
  EXPECT_LT(g_after, g_before - 0.05) << "the dynamic encoder's BCE against 'static'";
}

TEST(Dslr, TheAdversarialScaleWeighsTheAdversarialTermAlone) {
  const auto o = dslr_options();
  const auto s = random_scans(4, o);
  Dslr net(o);
  torch::NoGradGuard no_grad;
  for (int stage : {2, 3}) {
    net->begin_stage(stage);
    net->eval();  // the same statistics for every evaluation
    LossOptions loss;
    loss.adversarial_scale = 0;
    const auto none = dslr_loss(net, s.input, s.target, stage, loss);
    loss.adversarial_scale = 0.25;
    const auto quarter = dslr_loss(net, s.input, s.target, stage, loss);
    EXPECT_EQ(quarter.adversarial, none.adversarial) << stage;
    EXPECT_EQ(quarter.l1, none.l1) << stage;
    EXPECT_NEAR(quarter.total.item<double>() - none.total.item<double>(), 0.25 * 10.0 * none.adversarial, 1e-3)
        << stage;  // DSLR's own weight, 10, times the scale
  }
}

}  // namespace
}  // namespace glidr::model
