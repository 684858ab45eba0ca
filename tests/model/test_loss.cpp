// The training loss: each topology variant against its definition (the MST length, sorted
// deaths, the signature loss, the released level-set cost on a hand-made grid) and finite
// differences in double precision; the matched terms vanish exactly when the topologies agree
// and the embedding terms ignore a global scale; masking; the return head's cross-entropy.
#include <torch/torch.h>

#include <functional>

#include "model/glidr_net.hpp"
#include "model/loss.hpp"
#include "model/network.hpp"
#include "test_util.hpp"
#include "topo/persistence_h0.hpp"

namespace glidr::model {
namespace {

/// Checks d loss / d x of `loss` at x (double) against central differences at every `stride`-th
/// element.
void expect_gradient_matches_finite_differences(const std::function<torch::Tensor(const torch::Tensor&)>& loss,
                                                const torch::Tensor& x, int stride, double tolerance) {
  auto variable = x.clone().requires_grad_(true);
  loss(variable).backward();
  const auto analytic = variable.grad().flatten();
  const double eps = 1e-6;
  const auto flat = x.flatten();
  for (std::int64_t i = 0; i < flat.numel(); i += stride) {
    auto plus = flat.clone(), minus = flat.clone();
    plus[i] += eps;
    minus[i] -= eps;
    const double numeric =
        (loss(plus.view(x.sizes())).item<double>() - loss(minus.view(x.sizes())).item<double>()) / (2 * eps);
    EXPECT_NEAR(analytic[i].item<double>(), numeric, tolerance) << "element " << i;
  }
}

std::vector<const topo::H0Result*> pointers(const std::vector<topo::H0Result>& h0) {
  std::vector<const topo::H0Result*> out;
  for (const auto& h : h0) out.push_back(&h);
  return out;
}

std::vector<topo::H0Result> diagrams_of(const torch::Tensor& points, const torch::Tensor& valid) {
  std::vector<topo::H0Result> out;
  for (std::int64_t b = 0; b < points.size(0); ++b) out.push_back(target_h0(points[b], valid[b]));
  return out;
}

TEST(PaperTopologyLoss, EqualsTheMstLengthAndMatchesFiniteDifferences) {
  torch::manual_seed(3);
  const auto points = torch::randn({1, 40, 3}, torch::kFloat64);
  const auto valid = torch::ones({1, 40}, torch::kBool);
  const auto host = points.to(torch::kFloat32).contiguous();
  EXPECT_NEAR(topology_loss(points, valid, LossNorm::Scan).item<double>(),
              topo::persistence_h0(host.data_ptr<float>(), 40, 3).total_persistence(), 1e-5);
  expect_gradient_matches_finite_differences(
      [&](const torch::Tensor& x) { return topology_loss(x, valid, LossNorm::Scan); }, points, 7, 1e-5);
  EXPECT_NEAR(topology_loss(points, valid, LossNorm::Element).item<double>(),
              topology_loss(points, valid, LossNorm::Scan).item<double>() / 39, 1e-9);
}

TEST(MatchedDiagramLoss, IsTheSumOfSortedDeathDifferencesAndZeroOnTheTarget) {
  torch::manual_seed(4);
  const auto target = torch::randn({2, 50, 3}, torch::kFloat64);
  auto valid = torch::ones({2, 50}, torch::kBool);
  valid.index_put_({1, 7}, false);
  const auto h0 = diagrams_of(target, valid);
  EXPECT_EQ(diagram_loss(target, target, valid, pointers(h0), LossNorm::Scan).item<double>(), 0.0);
  // A scaled copy: every death scales, so the cost is (s - 1) times the MST length.
  const auto scaled = target * 1.5;
  double expected = 0;
  for (const auto& h : h0) expected += 0.5 * h.total_persistence();
  EXPECT_NEAR(diagram_loss(scaled, target, valid, pointers(h0), LossNorm::Scan).item<double>(), expected / 2, 1e-4);
  // Against a hand computation of sorted deaths on another set.
  const auto other = torch::randn({2, 50, 3}, torch::kFloat64);
  const auto own = diagrams_of(other, valid);
  double by_hand = 0;
  for (int b = 0; b < 2; ++b)
    for (std::size_t k = 0; k < own[std::size_t(b)].pairs.size(); ++k)
      by_hand += std::abs(double(own[std::size_t(b)].pairs[k].death) - double(h0[std::size_t(b)].pairs[k].death));
  EXPECT_NEAR(diagram_loss(other, target, valid, pointers(h0), LossNorm::Scan).item<double>(), by_hand / 2, 1e-4);
  expect_gradient_matches_finite_differences(
      [&](const torch::Tensor& x) { return diagram_loss(x, target, valid, pointers(h0), LossNorm::Scan); }, other, 11,
      1e-5);
  // A node count that differs from the target's is an error, not a silent mismatch.
  auto fewer = valid.clone();
  fewer.index_put_({0, 3}, false);
  EXPECT_ERROR_MENTIONS(diagram_loss(other, target, fewer, pointers(h0), LossNorm::Scan), "nodes and its target");
}

TEST(MatchedSignatureLoss, VanishesOnAScaledCopyAndIgnoresAGlobalScale) {
  torch::manual_seed(5);
  const auto target = torch::randn({2, 60, 3}, torch::kFloat64) * 10;
  auto valid = torch::ones({2, 60}, torch::kBool);
  valid.index_put_({0, 11}, false);
  const auto h0 = diagrams_of(target, valid);
  // The target itself, rotated, shifted and scaled into 16 dimensions: the same topology.
  const auto rotation = std::get<0>(torch::linalg_qr(torch::randn({16, 16}, torch::kFloat64)));
  const auto lifted = torch::cat({target, torch::zeros({2, 60, 13}, torch::kFloat64)}, 2);
  const auto same = torch::matmul(lifted, rotation) * 0.037 + 4.0;
  EXPECT_NEAR(signature_loss(same, target, valid, pointers(h0), LossNorm::Scan).item<double>(), 0.0, 1e-20);

  const auto embedding = torch::randn({2, 60, 16}, torch::kFloat64);
  const double loss = signature_loss(embedding, target, valid, pointers(h0), LossNorm::Scan).item<double>();
  EXPECT_GT(loss, 1e-3);
  for (double s : {1e-3, 0.5, 7.0, 1e4})
    EXPECT_NEAR(signature_loss(embedding * s, target, valid, pointers(h0), LossNorm::Scan).item<double>(), loss,
                1e-9 * loss)
        << s;
  // So its gradient has no radial part: shrinking the embedding is not a way down.
  auto z = embedding.clone().requires_grad_(true);
  signature_loss(z, target, valid, pointers(h0), LossNorm::Scan).backward();
  EXPECT_NEAR((z.grad() * embedding).sum().item<double>(), 0.0, 1e-9);
  expect_gradient_matches_finite_differences(
      [&](const torch::Tensor& x) { return signature_loss(x, target, valid, pointers(h0), LossNorm::Scan); }, embedding,
      37, 1e-6);
}

/// Superlevel H0 lifetimes on a 4 x 4 grid by hand: three peaks in a flat field.
TEST(AuthorsCodeLoss, IsTheSumOfLevelSetLifetimesButTheLargest) {
  // 9 . . 8 / . . . . / . . . . / 7 . . .  with 1 elsewhere: peaks 9, 8, 7 merge at 1.
  std::vector<double> grid(16, 1.0);
  grid[0] = 9;
  grid[3] = 8;
  grid[12] = 7;
  const auto values = torch::tensor(grid, torch::kFloat64).unsqueeze(0);
  // Lifetimes: essential |(-1) - 9| = 10 (left out, the largest), 8 - 1 = 7, 7 - 1 = 6.
  EXPECT_NEAR(authors_code_loss(values).item<double>(), 13.0, 1e-12);
  // Values below the essential death of -1: the essential class is no longer the largest.
  const auto low = values - 20.0;  // peaks -11, -12, -13 over -19: lifetimes |(-1) + 11| = 10, 7, 6
  EXPECT_NEAR(authors_code_loss(low).item<double>(), 13.0, 1e-12);
  torch::manual_seed(6);
  expect_gradient_matches_finite_differences([](const torch::Tensor& x) { return authors_code_loss(x); },
                                             torch::rand({3, 16}, torch::kFloat64), 1, 1e-6);
}

TEST(AuthorsCodeLoss, TakesTheReleasedTensorsFirstSixteenValues) {
  torch::manual_seed(7);
  const auto features = torch::randn({2, 40, 5}, torch::kFloat64);
  auto valid = torch::ones({2, 40}, torch::kBool);
  valid.index_put_({0, 0}, false);  // scan 0's first valid node is node 1
  const auto values = authors_code_edge_values(features, valid);
  ASSERT_EQ(values.sizes(), (std::vector<std::int64_t>{2, 16}));
  for (std::int64_t b = 0; b < 2; ++b) {
    const std::int64_t first = b == 0 ? 1 : 0;
    // Brute force: distances from the first valid node, the 16 nearest valid nodes in order.
    std::vector<std::pair<double, std::int64_t>> d;
    for (std::int64_t j = 0; j < 40; ++j)
      if (valid[b][j].item<bool>()) d.push_back({(features[b][j] - features[b][first]).pow(2).sum().item<double>(), j});
    std::sort(d.begin(), d.end());
    EXPECT_EQ(d[0].second, first);  // self first
    for (int k = 0; k < 16; ++k)
      EXPECT_DOUBLE_EQ(values[b][k].item<double>(),
                       (features[b][d[std::size_t(k)].second][0] - features[b][first][0]).item<double>());
  }
  const auto xyz = torch::randn({1, 40, 3}, torch::kFloat64);
  const auto output = authors_code_output_values(xyz, valid.slice(0, 0, 1));
  for (int k = 0; k < 16; ++k) EXPECT_DOUBLE_EQ(output[0][k].item<double>(), xyz[0][k + 1][0].item<double>());
}

NetOptions small_net() {
  NetOptions o;
  o.widths = {16, 32, 32, 64};
  o.decoder = {32, 16, 8};
  o.k = 8;
  o.height = 8;
  o.width = 32;
  return o;
}

TEST(GlidrLoss, MasksEmptyPixelsAndCountsEveryTermOfEveryVariant) {
  torch::manual_seed(8);
  Generator net(small_net());
  const auto xyz = torch::randn({2, 256, 3});
  auto input_valid = torch::ones({2, 256}, torch::kBool);
  for (int i = 0; i < 256; i += 4) input_valid.index_put_({0, i}, false);
  auto both_valid = input_valid.clone();
  for (int i = 1; i < 256; i += 9) both_valid.index_put_({1, i}, false);  // no static return there
  const auto out = net.forward(xyz, input_valid);
  auto target_xyz = out.xyz.detach().clone();
  target_xyz.index_put_({0, 0}, torch::tensor({100.f, 100.f, 100.f}));  // an invalid pixel: ignored
  target_xyz.index_put_({1, 1}, torch::tensor({100.f, 100.f, 100.f}));  // no static return: ignored by L1
  const LossTarget target{target_xyz, both_valid, input_valid, {}, {}, {}};
  for (auto topology : {Topology::Paper, Topology::AuthorsCode, Topology::Matched}) {
    LossOptions options;
    options.topology = topology;
    const auto terms = glidr_loss(out, target, options);
    SCOPED_TRACE(topology_name(topology));
    EXPECT_NEAR(terms.l1, 0.0, 1e-6);
    EXPECT_GT(terms.topo_128, 0);
    EXPECT_GT(terms.topo_512, 0);
    if (topology == Topology::Matched)
      EXPECT_NEAR(terms.topo_out, 0.0, 1e-4);  // the output is its own target
    else
      EXPECT_GT(terms.topo_out, 0);
    EXPECT_GT(terms.return_bce, 0);
  }
  LossOptions none;
  none.topology = Topology::None;
  const auto plain = glidr_loss(out, target, none);
  EXPECT_EQ(plain.topo_out, 0.0);
  EXPECT_EQ(plain.topo_128, 0.0);
  // The return head: cross-entropy over the input's nodes, target "the static scene has a return".
  const auto p = torch::sigmoid(out.return_logit.detach().to(torch::kFloat64));
  const auto y = both_valid.to(torch::kFloat64), w = input_valid.to(torch::kFloat64);
  const double bce = (-(y * p.log() + (1 - y) * (1 - p).log()) * w).sum().item<double>() / 2;
  EXPECT_NEAR(plain.return_bce, bce, 1e-3 * bce);
  plain.total.backward();
}

TEST(GlidrLoss, TopologyNamesRoundTripAndUnknownOnesAreRefused) {
  for (auto t : {Topology::None, Topology::Paper, Topology::AuthorsCode, Topology::Matched})
    EXPECT_EQ(parse_topology(topology_name(t)), t);
  EXPECT_ERROR_MENTIONS(parse_topology("sparkle"), "unknown topology loss 'sparkle'");
}

}  // namespace
}  // namespace glidr::model
