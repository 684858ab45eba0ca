// The GLiDR network: kNN against brute force, the factorised EdgeConv against the naive
// materialised layer in double precision (values and gradients), masking of empty pixels, the
// return head, and checkpoints. The loss: test_loss.cpp.
#include <torch/torch.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <random>
#include <set>

#include "core/atomic_file.hpp"
#include "model/checkpoint.hpp"
#include "model/edge_ops.hpp"
#include "model/glidr_net.hpp"
#include "model/spatial_knn.hpp"
#include "model/top_k.hpp"
#include "oracles/naive_edgeconv.hpp"
#include "test_util.hpp"

namespace glidr::model {
namespace {

torch::Tensor valid_mask(std::int64_t B, std::int64_t N, int every_invalid) {
  auto valid = torch::ones({B, N}, torch::kBool);
  for (std::int64_t i = 0; i < N; i += every_invalid) valid.index_put_({0, i}, false);
  return valid;
}

/// Checks knn_indices on f [B, N, C] against brute force in double: each row's neighbours, in
/// order, are at the k smallest distances among the valid nodes (compared by distance, so that
/// float near-ties at the k-th place cannot fail it), all distinct and valid.
void expect_knn_matches_brute_force(const torch::Tensor& f, const torch::Tensor& valid, int k) {
  const auto index = knn_indices(f, valid, k);
  const std::int64_t B = f.size(0), N = f.size(1);
  ASSERT_EQ(index.sizes(), (std::vector<std::int64_t>{B, N, k}));
  const auto fd = f.to(torch::kFloat64);
  for (std::int64_t b = 0; b < B; ++b)
    for (std::int64_t i = 0; i < N; i += 13) {
      const auto d2 = (fd[b] - fd[b][i]).pow(2).sum(1);  // [N]
      std::vector<double> all;
      for (std::int64_t j = 0; j < N; ++j)
        if (valid[b][j].item<bool>()) all.push_back(d2[j].item<double>());
      std::sort(all.begin(), all.end());
      std::set<std::int64_t> distinct;
      for (int t = 0; t < k; ++t) {
        const std::int64_t j = index[b][i][t].item<std::int64_t>();
        ASSERT_TRUE(valid[b][j].item<bool>()) << "batch " << b << " node " << i << " neighbour " << t;
        EXPECT_NEAR(d2[j].item<double>(), all[std::size_t(t)], 1e-4 * (1 + all[std::size_t(t)]))
            << "batch " << b << " node " << i << " rank " << t;
        distinct.insert(j);
      }
      EXPECT_EQ(distinct.size(), std::size_t(k)) << "batch " << b << " node " << i;
    }
}

TEST(Knn, MatchesBruteForceAndAvoidsInvalidNodes) {
  torch::manual_seed(1);
  expect_knn_matches_brute_force(torch::randn({2, 200, 7}), valid_mask(2, 200, 5), 10);
}

TEST(Knn, MatchesBruteForceAcrossManyTiles) {
  // 600 nodes: five 128-row tiles, the last one partial, an odd count for the round schedule.
  torch::manual_seed(11);
  for (int channels : {3, 40})
    expect_knn_matches_brute_force(torch::randn({2, 600, channels}), valid_mask(2, 600, 9), 20);
  // Spatially coherent features (a smooth curve), as the network's are: the fast path that skips
  // whole chunks of a tile is taken.
  const auto s = torch::linspace(0, 20, 600).view({1, 600, 1});
  expect_knn_matches_brute_force(torch::cat({torch::cos(s), torch::sin(s), 0.1 * s}, 2), valid_mask(1, 600, 7), 20);
}

TEST(Knn, TiesGoToTheLowerIndexAndFewValidNodesFillWithInvalidOnes) {
  // Four copies of each of 150 distinct grid points (integers: every product is exact, so the
  // copies' scores are equal bit for bit): every node's 4 nearest are its copies, at distance 0,
  // and the ties are broken by index whatever tile they come from.
  const auto i = torch::arange(150);
  const auto base = torch::stack({i % 5, (i / 5) % 6, i / 30}, 1).to(torch::kFloat32).unsqueeze(0);
  const auto f = base.repeat({1, 4, 1});  // node j = copy j / 150 of point j % 150
  const auto index = knn_indices(f, torch::ones({1, 600}, torch::kBool), 4);
  for (std::int64_t node = 0; node < 600; node += 37)
    for (std::int64_t t = 0; t < 4; ++t)
      EXPECT_EQ(index[0][node][t].item<std::int64_t>(), node % 150 + 150 * t) << "node " << node;
  // Only 3 valid nodes and k = 5: the 3 valid ones first, then invalid ones by index. In 3-d
  // (the k-d tree) and in 4-d (the Gram route).
  auto valid = torch::zeros({1, 300}, torch::kBool);
  for (int j : {5, 140, 290}) valid.index_put_({0, j}, true);
  for (int channels : {3, 4}) {
    const auto few = knn_indices(torch::randn({1, 300, channels}), valid, 5);
    for (std::int64_t i = 0; i < 300; i += 29) {
      std::set<std::int64_t> first3;
      for (int t = 0; t < 3; ++t) first3.insert(few[0][i][t].item<std::int64_t>());
      EXPECT_EQ(first3, (std::set<std::int64_t>{5, 140, 290})) << "node " << i << ", " << channels << "-d";
      EXPECT_EQ(few[0][i][3].item<std::int64_t>(), 0);
      EXPECT_EQ(few[0][i][4].item<std::int64_t>(), 1);
    }
  }
}

TEST(Knn, NonFiniteNodesAreLeftOutAndTheKdTreeMatchesTheGramRoute) {
  // Scan-like coordinates (metres / 50) with one NaN and one Inf node: in both routes neither is
  // anyone's neighbour (an Inf feature once made every node's nearest the Inf node in the Gram
  // route). Elsewhere the tree's neighbours (3-d) are the Gram route's (the same points padded to
  // 4-d with a zero, which leaves every distance unchanged) as sets, up to float near-ties at the
  // k-th place: the two round differently.
  torch::manual_seed(5);
  auto f = torch::randn({1, 700, 3}) * torch::tensor({20.f, 20.f, 1.f}) / 50.f;
  f.index_put_({0, 10, 1}, std::numeric_limits<float>::quiet_NaN());
  f.index_put_({0, 20, 0}, std::numeric_limits<float>::infinity());
  const auto valid = torch::ones({1, 700}, torch::kBool);
  const auto tree = knn_indices(f, valid, 20);
  EXPECT_FALSE((tree == 10).any().item<bool>());
  EXPECT_FALSE((tree == 20).any().item<bool>());
  const auto gram = knn_indices(torch::cat({f, torch::zeros({1, 700, 1})}, 2), valid, 20);
  EXPECT_FALSE((gram == 10).any().item<bool>());
  EXPECT_FALSE((gram == 20).any().item<bool>());
  std::int64_t same = 0, rows = 0;
  for (std::int64_t i = 0; i < 700; ++i) {
    if (i == 10 || i == 20) continue;
    ++rows;
    const bool eq = std::get<0>(tree[0][i].sort()).equal(std::get<0>(gram[0][i].sort()));
    same += eq;
  }
  EXPECT_GE(same, rows - 2) << same << " of " << rows << " rows agree";
  expect_knn_matches_brute_force(f.slice(1, 21, 700), valid.slice(1, 21, 700), 20);
}

TEST(Knn, KdTreeEqualsBruteForceExactly) {
  // The k-d tree against a brute-force scan with the same float distance and the same (distance,
  // index) order: identical rows, over random sizes, dimensions 1-3, k, masks, and integer
  // coordinates full of exact ties.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 120; ++trial) {
    const int n = 1 + int(rng() % 300), dim = 1 + int(rng() % 3), k = 1 + int(rng() % std::min(n, 25));
    std::vector<float> p(std::size_t(n * dim));
    std::uniform_int_distribution<int> grid(0, 5);
    std::normal_distribution<float> normal;
    for (auto& v : p) v = trial % 2 ? float(grid(rng)) : normal(rng);
    std::unique_ptr<bool[]> valid(new bool[std::size_t(n)]);
    for (int i = 0; i < n; ++i) valid[std::size_t(i)] = trial % 3 == 0 || rng() % 4 != 0;
    std::vector<std::int32_t> out(std::size_t(n * k));
    spatial_knn(p.data(), valid.get(), n, dim, k, out.data());
    for (int i = 0; i < n; ++i) {
      std::vector<std::uint64_t> keys(static_cast<std::size_t>(k));
      TopK brute(keys.data(), k);
      for (int j = 0; j < n; ++j) {
        if (!valid[std::size_t(j)]) continue;
        float d = 0.f;
        for (int c = 0; c < dim; ++c)
          d += (p[std::size_t(i * dim + c)] - p[std::size_t(j * dim + c)]) *
               (p[std::size_t(i * dim + c)] - p[std::size_t(j * dim + c)]);
        brute.offer(d, j);
      }
      std::vector<std::int32_t> expected;
      for (int t = 0; t < brute.filled(); ++t) expected.push_back(brute.index(t));
      for (int j = 0; int(expected.size()) < k; ++j)  // then the invalid nodes by index
        if (std::find(expected.begin(), expected.end(), j) == expected.end()) expected.push_back(j);
      ASSERT_EQ(std::vector<std::int32_t>(out.begin() + i * k, out.begin() + (i + 1) * k), expected)
          << "trial " << trial << " (n " << n << ", dim " << dim << ", k " << k << ") node " << i;
    }
  }
}

/// Runs the fast layer (float) and the naive reference (double) on the same input and graph and
/// compares outputs and the gradients of a fixed random projection of the outputs.
void compare_fast_and_reference(bool training) {
  torch::manual_seed(2);
  EdgeConv layer(EdgeConvOptions(5, 8).k(6));
  {
    torch::NoGradGuard no_grad;
    layer->gamma.copy_(torch::randn({8}));  // some negative scales: the min branch is exercised
    layer->beta.copy_(torch::randn({8}));
    layer->running_mean.copy_(torch::randn({8}));
    layer->running_var.copy_(torch::rand({8}) + 0.5);
  }
  layer->train(training);
  const auto features = torch::randn({2, 64, 5});
  const auto valid = valid_mask(2, 64, 7);
  const auto index = knn_indices(features, valid, 6);
  const auto projection = torch::randn({2, 64, 8}, torch::kFloat64);

  auto x_fast = features.clone().requires_grad_(true);
  const auto saved_mean = layer->running_mean.clone(), saved_var = layer->running_var.clone();
  const auto fast = layer->forward(x_fast, valid);
  (fast.to(torch::kFloat64) * projection).sum().backward();
  const auto grad_w_fast = layer->weight.grad().clone(), grad_g_fast = layer->gamma.grad().clone();
  layer->zero_grad();
  {
    torch::NoGradGuard no_grad;
    layer->running_mean.copy_(saved_mean);
    layer->running_var.copy_(saved_var);
  }
  auto x_ref = features.to(torch::kFloat64).requires_grad_(true);
  const auto reference = test::naive_edgeconv(*layer, x_ref, valid, index);
  (reference * projection).sum().backward();

  EXPECT_TRUE(torch::allclose(fast.to(torch::kFloat64), reference, 1e-4, 1e-4))
      << (fast.to(torch::kFloat64) - reference).abs().max();
  EXPECT_TRUE(torch::allclose(x_fast.grad().to(torch::kFloat64), x_ref.grad(), 1e-3, 1e-4))
      << (x_fast.grad().to(torch::kFloat64) - x_ref.grad()).abs().max();
  EXPECT_TRUE(torch::allclose(grad_w_fast.to(torch::kFloat64), layer->weight.grad().to(torch::kFloat64), 1e-3, 1e-3));
  EXPECT_TRUE(torch::allclose(grad_g_fast.to(torch::kFloat64), layer->gamma.grad().to(torch::kFloat64), 1e-3, 1e-3));
}

TEST(EdgeConv, FactorisedLayerEqualsTheNaiveOneInTraining) { compare_fast_and_reference(true); }
TEST(EdgeConv, FactorisedLayerEqualsTheNaiveOneInEvaluation) { compare_fast_and_reference(false); }

TEST(EdgeConv, FusedInferencePassEqualsTheNaiveLayer) {
  torch::manual_seed(6);
  EdgeConv layer(EdgeConvOptions(5, 8).k(6));
  torch::NoGradGuard no_grad;
  layer->gamma.copy_(torch::randn({8}));
  layer->beta.copy_(torch::randn({8}));
  layer->running_mean.copy_(torch::randn({8}));
  layer->running_var.copy_(torch::rand({8}) + 0.5);
  layer->eval();
  const auto features = torch::randn({2, 64, 5});
  const auto valid = valid_mask(2, 64, 7);
  const auto fused = layer->forward(features, valid);  // no grad, eval: the fused kernel
  const auto reference =
      test::naive_edgeconv(*layer, features.to(torch::kFloat64), valid, knn_indices(features, valid, 6));
  EXPECT_TRUE(torch::allclose(fused.to(torch::kFloat64), reference, 1e-4, 1e-4));
}

TEST(ParallelLinear, EqualsMatmulInValuesAndGradients) {
  torch::manual_seed(8);
  auto x = torch::randn({3, 700, 17}, torch::requires_grad());
  auto w = torch::randn({9, 17}, torch::requires_grad());
  const auto projection = torch::randn({3, 700, 9});
  (parallel_linear(x, w) * projection).sum().backward();
  const auto gx = x.grad().clone(), gw = w.grad().clone();
  x.grad().zero_();
  w.grad().zero_();
  const auto expected = torch::matmul(x, w.t());
  (expected * projection).sum().backward();
  EXPECT_TRUE(torch::allclose(parallel_linear(x, w), expected, 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(gx, x.grad(), 1e-4, 1e-4));
  EXPECT_TRUE(torch::allclose(gw, w.grad(), 1e-3, 1e-4));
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

TEST(GlidrNet, OutputsAndEmbeddingsHaveTheirShapesAndIgnoreEmptyPixels) {
  torch::manual_seed(4);
  Generator net(small_net());
  const auto xyz = torch::randn({2, 256, 3});
  auto valid = valid_mask(2, 256, 9);
  const auto out = net.forward(xyz, valid);
  EXPECT_EQ(out.xyz.sizes(), (std::vector<std::int64_t>{2, 256, 3}));
  EXPECT_EQ(out.return_logit.sizes(), (std::vector<std::int64_t>{2, 256}));
  EXPECT_EQ(out.embedding_64.size(2), 16);
  EXPECT_EQ(out.embedding_128.size(2), 32);
  EXPECT_EQ(out.embedding_512.size(2), 64);
  // In evaluation, what an empty pixel holds cannot change the outputs of valid pixels.
  net.module()->eval();
  torch::NoGradGuard no_grad;
  auto moved = xyz.clone();
  for (std::int64_t i = 0; i < 256; i += 9) moved[0][i] = torch::tensor({50.f, -20.f, 3.f});
  const auto a = net.forward(xyz, valid).xyz, b = net.forward(moved, valid).xyz;
  EXPECT_TRUE(torch::allclose(a.index({valid}), b.index({valid}), 1e-5, 1e-5));
}

TEST(GlidrNet, InferenceOnTheValidNodesAloneEqualsTheWholeNetwork) {
  // Inference runs each scan's valid nodes alone: the outputs at valid nodes are those of all
  // nodes through every layer, zeros elsewhere; a scan with fewer than k valid nodes runs whole.
  torch::manual_seed(6);
  GlidrNet net(small_net());
  const auto xyz = torch::randn({2, 300, 3});
  auto valid = valid_mask(2, 300, 5);  // scan 0: every 5th node empty
  valid[1].fill_(false);
  for (int j : {3, 50, 100, 150, 200, 250, 299}) valid.index_put_({1, j}, true);  // scan 1: 7 < k = 8
  torch::NoGradGuard no_grad;
  net->train();
  net->forward(xyz, valid);  // running statistics away from their initial values
  net->eval();
  const auto fast = net->forward(xyz, valid), whole = net->forward_all_nodes(xyz, valid);
  const auto kept = valid[0], empty = ~valid[0];
  for (const auto& [a, b] : {std::pair{fast.xyz, whole.xyz},
                             {fast.return_logit, whole.return_logit},
                             {fast.embedding_64, whole.embedding_64},
                             {fast.embedding_128, whole.embedding_128},
                             {fast.embedding_512, whole.embedding_512}}) {
    EXPECT_TRUE(torch::allclose(a[0].index({kept}), b[0].index({kept}), 1e-5, 1e-6));
    EXPECT_EQ(a[0].index({empty}).abs().max().item<float>(), 0.f);
    EXPECT_TRUE(a[1].equal(b[1]));
  }
}

TEST(GlidrNet, WithoutAReturnHeadItIsThePapersNetwork) {
  NetOptions o = small_net();
  o.return_head = false;
  Generator net(o);
  const auto out = net.forward(torch::randn({1, 256, 3}), valid_mask(1, 256, 5));
  EXPECT_FALSE(out.return_logit.defined());
  EXPECT_EQ(out.xyz.sizes(), (std::vector<std::int64_t>{1, 256, 3}));
  // Checkpoints written before the return head existed say nothing about it: none.
  auto json = to_json(o);
  json.erase("return_head");
  EXPECT_FALSE(net_options_from_json(json, "old.pt").return_head);
  EXPECT_TRUE(net_options_from_json(to_json(small_net()), "new.pt").return_head);
}

TEST(RangeCnn, MapsTheImageToAnImage) {
  NetOptions o = small_net();
  o.arch = "cnn";
  Generator net(o);
  const auto out = net.forward(torch::randn({2, 256, 3}), valid_mask(2, 256, 3));
  EXPECT_EQ(out.xyz.sizes(), (std::vector<std::int64_t>{2, 256, 3}));
  EXPECT_EQ(out.return_logit.sizes(), (std::vector<std::int64_t>{2, 256}));
  o.arch = "transformer";
  EXPECT_ERROR_MENTIONS(Generator{o}, "unknown architecture 'transformer'");
}

TEST(Checkpoint, RoundTripsAndRejectsCorruptOrMismatchedFiles) {
  test::TempDir dir;
  torch::manual_seed(5);
  Generator net(small_net());
  torch::optim::Adam adam(net.module()->parameters(), torch::optim::AdamOptions(1e-3));
  CheckpointMeta meta;
  meta.config = {{"net", to_json(net.options())}, {"lr", 1e-3}};
  meta.epochs_done = 3;
  meta.rng_state = "42";
  save_checkpoint(dir / "a.pt", net, &adam, meta);
  const auto loaded = load_generator(dir / "a.pt");
  const auto reloaded = loaded.module()->named_parameters();
  for (const auto& item : net.module()->named_parameters()) {
    EXPECT_TRUE(torch::equal(item.value(), reloaded[item.key()])) << item.key();
  }
  EXPECT_EQ(read_checkpoint_meta(dir / "a.pt").epochs_done, 3);

  const std::string bytes = read_file(dir / "a.pt");
  test::write_bytes(dir / "cut.pt", bytes.substr(0, bytes.size() / 2));
  EXPECT_ERROR_MENTIONS(load_generator(dir / "cut.pt"), "cut.pt", "truncated checkpoint");
  test::write_bytes(dir / "junk.pt", "not a checkpoint");
  EXPECT_ERROR_MENTIONS(load_generator(dir / "junk.pt"), "junk.pt", "not a glidr checkpoint");
  // One flipped byte anywhere in the archive is caught by the checksum before Torch reads it
  // (fuzz_checkpoint crashed libtorch's unpickler with such files).
  for (std::size_t at : {std::size_t(40), bytes.size() / 2, bytes.size() - 1}) {
    std::string flipped = bytes;
    flipped[at] = char(flipped[at] ^ 0x20);
    test::write_bytes(dir / "flipped.pt", flipped);
    EXPECT_ERROR_MENTIONS(load_generator(dir / "flipped.pt"), "flipped.pt", "checksum mismatch");
  }
  // The bare Torch archive (the envelope stripped) is refused too.
  test::write_bytes(dir / "bare.pt", bytes.substr(32));
  EXPECT_ERROR_MENTIONS(load_generator(dir / "bare.pt"), "bare.pt", "not a glidr checkpoint");
  EXPECT_ERROR_MENTIONS(load_generator(dir / "missing.pt"), "missing.pt", "no such checkpoint");
  NetOptions other = small_net();
  other.widths = {16, 32, 32, 32};
  Generator different(other);
  EXPECT_ERROR_MENTIONS(load_checkpoint(dir / "a.pt", different, nullptr), "a.pt", "differs from the requested");
}

}  // namespace
}  // namespace glidr::model
