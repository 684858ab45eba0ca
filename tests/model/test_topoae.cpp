// The topological autoencoder baseline (model/topoae.hpp): shapes and the 2-d code; its signature
// loss between the batch's inputs and codes (model/loss.hpp): exactly zero when the codes are a
// scaled, shifted isometric copy of the inputs, unchanged by a global scale of the codes, and
// its gradient against central differences in double precision.
#include <torch/torch.h>

#include "core/error.hpp"
#include "model/loss.hpp"
#include "model/topoae.hpp"
#include "test_util.hpp"

namespace glidr::model {
namespace {

NetOptions topoae_options() {
  NetOptions o;
  o.arch = "topoae";
  return o;
}

TEST(TopoAe, ScansGoThroughATwoDimensionalCodeToNodeOutputs) {
  torch::manual_seed(1);
  TopoAe net(topoae_options());
  const auto xyz = torch::randn({3, 2048, 3});
  const auto valid = torch::rand({3, 2048}) > 0.2;
  const auto out = net->forward(xyz, valid);
  EXPECT_EQ(out.xyz.sizes(), (std::vector<std::int64_t>{3, 2048, 3}));
  EXPECT_EQ(out.return_logit.sizes(), (std::vector<std::int64_t>{3, 2048}));
  EXPECT_EQ(out.code.sizes(), (std::vector<std::int64_t>{3, kTopoAeLatent}));
  EXPECT_EQ(out.code_input.sizes(), (std::vector<std::int64_t>{3, 2048 * 3}));
  EXPECT_FALSE(out.code_input.requires_grad());
  EXPECT_EQ(
      out.code_input.index({~valid.view({3, 2048, 1}).expand({3, 2048, 3}).reshape({3, -1})}).abs().max().item<float>(),
      0.f);
  auto residual = topoae_options();
  residual.residual = true;
  EXPECT_ERROR_MENTIONS(TopoAe{residual}, "--residual");
  EXPECT_EQ(Generator(topoae_options()).forward(xyz, valid).code.size(1), kTopoAeLatent);
}

/// Inputs [B, D] that are 2-d points `code` [B, 2] placed isometrically in D dimensions.
torch::Tensor isometric_inputs(const torch::Tensor& code, std::int64_t D) {
  const auto basis = std::get<0>(torch::linalg::qr(torch::randn({D, 2}, code.options())));  // [D, 2] orthonormal
  return code.matmul(basis.t());
}

TEST(TopoAe, TheSignatureLossIsZeroForAnIsometricCodeAndIgnoresTheCodesScale) {
  torch::manual_seed(2);
  const auto code = torch::randn({8, 2}, torch::kDouble);
  const auto input = isometric_inputs(code, 96);
  EXPECT_LT(latent_signature_loss(3.0 * code + 5.0, 0.2 * input).item<double>(), 1e-20);
  const auto other = torch::randn({8, 2}, torch::kDouble);
  const double loss = latent_signature_loss(other, input).item<double>();
  EXPECT_GT(loss, 1e-3);
  EXPECT_NEAR(latent_signature_loss(7.0 * other, input).item<double>(), loss, 1e-12 * loss);
  EXPECT_EQ(latent_signature_loss(other.slice(0, 0, 1), input.slice(0, 0, 1)).item<double>(),
            0.0);  // one scan: no edge
}

TEST(TopoAe, TheSignatureLossHasTheGradientOfItsCentralDifferences) {
  torch::manual_seed(3);
  const auto input = torch::randn({8, 30}, torch::kDouble);
  auto code = torch::randn({8, 2}, torch::kDouble).requires_grad_(true);
  latent_signature_loss(code, input).backward();
  const auto grad = code.grad().clone();
  torch::NoGradGuard no_grad;
  for (std::int64_t i = 0; i < 16; ++i) {
    const double eps = 1e-6, x = code.view(-1)[i].item<double>();
    code.view(-1)[i].fill_(x + eps);
    const double up = latent_signature_loss(code, input).item<double>();
    code.view(-1)[i].fill_(x - eps);
    const double down = latent_signature_loss(code, input).item<double>();
    code.view(-1)[i].fill_(x);
    EXPECT_NEAR(grad.view(-1)[i].item<double>(), (up - down) / (2 * eps), 1e-6) << i;
  }
}

TEST(TopoAe, TheLossAddsTheLatentTermWithItsWeight) {
  torch::manual_seed(4);
  TopoAe net(topoae_options());
  const auto xyz = torch::randn({4, 2048, 3});
  const auto valid = torch::ones({4, 2048}, torch::kBool);
  const auto out = net->forward(xyz, valid);
  LossTarget target{xyz, valid, valid, {}, {}, {}};
  LossOptions options;
  options.topology = Topology::None;
  options.lambda_latent = 0;
  const auto without = glidr_loss(out, target, options);
  options.lambda_latent = 2.5;
  const auto with = glidr_loss(out, target, options);
  EXPECT_GT(with.topo_latent, 0);
  EXPECT_NEAR(with.total.item<double>(), without.total.item<double>() + 2.5 * with.topo_latent, 1e-3);
}

}  // namespace
}  // namespace glidr::model
