// The topological autoencoder baseline (model/topoae.hpp): shapes and the 2-d code; its signature
// loss between the batch's inputs and codes (model/loss.hpp): exactly zero when the codes are a
// scaled, shifted isometric copy of the inputs, unchanged by a global scale of the codes, and
// its gradient against central differences in double precision.
#include <torch/torch.h>

#include "core/error.hpp"
#include "model/loss.hpp"
#include "model/network.hpp"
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
  const auto coded = net->forward_coded(xyz, valid);
  EXPECT_EQ(coded.output.xyz.sizes(), (std::vector<std::int64_t>{3, 2048, 3}));
  EXPECT_EQ(coded.output.return_logit.sizes(), (std::vector<std::int64_t>{3, 2048}));
  EXPECT_EQ(coded.code.sizes(), (std::vector<std::int64_t>{3, kTopoAeLatent}));
  EXPECT_EQ(coded.input.sizes(), (std::vector<std::int64_t>{3, 2048 * 3}));
  EXPECT_FALSE(coded.input.requires_grad());
  EXPECT_EQ(
      coded.input.index({~valid.view({3, 2048, 1}).expand({3, 2048, 3}).reshape({3, -1})}).abs().max().item<float>(),
      0.f);
  EXPECT_TRUE(torch::equal(net->forward(xyz, valid).xyz, coded.output.xyz));
  auto residual = topoae_options();
  residual.residual = true;
  EXPECT_ERROR_MENTIONS(TopoAe{residual}, "--residual");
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

TEST(TopoAe, ItsLossIsTheReconstructionPlusTheWeightedLatentTerm) {
  torch::manual_seed(4);
  Generator net(topoae_options());
  const auto xyz = torch::randn({4, 2048, 3});
  const auto valid = torch::ones({4, 2048}, torch::kBool);
  LossTarget target{xyz, valid, valid, {}, {}, {}};
  LossOptions options;
  options.topology = Topology::None;
  options.lambda_latent = 2.5;
  auto& network = net.network();
  const auto with = network.training_loss(xyz, target, options, 0);
  // The oracle: the reconstruction of the plain GLiDR loss, and the signature loss of the code
  // against the input as the encoder reads it, from the module itself.
  const auto module = std::dynamic_pointer_cast<TopoAeImpl>(net.module());
  ASSERT_TRUE(module);
  const auto coded = module->forward_coded(xyz, valid);
  const auto reconstruction = glidr_loss(coded.output, target, options);
  const double latent = latent_signature_loss(coded.code, coded.input).item<double>();
  EXPECT_GT(latent, 0);
  EXPECT_NEAR(with.topo_latent, latent, 1e-6 * latent);
  EXPECT_NEAR(with.total.item<double>(), reconstruction.total.item<double>() + 2.5 * latent, 1e-3);
  options.lambda_latent = 0;
  const auto without = network.training_loss(xyz, target, options, 0);
  EXPECT_EQ(without.topo_latent, 0);
  EXPECT_NEAR(without.total.item<double>(), reconstruction.total.item<double>(), 1e-4);
}

}  // namespace
}  // namespace glidr::model
