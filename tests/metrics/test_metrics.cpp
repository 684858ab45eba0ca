// Metrics against oracles: brute force for CD, every permutation (tiny sets) and the Hungarian
// method (larger ones) for EMD, hand-computed values for JSD, MMD and RMSE in both variants.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "core/error.hpp"
#include "data/kitti.hpp"
#include "metrics/authors_metrics.hpp"
#include "metrics/emd.hpp"
#include "metrics/point_metrics.hpp"
#include "metrics/scan_metrics.hpp"
#include "oracles/full_row_auction.hpp"
#include "oracles/hungarian.hpp"
#include "oracles/naive_mmd.hpp"
#include "test_util.hpp"

namespace glidr::metrics {
namespace {

Points3f random_points(std::size_t n, std::uint32_t seed, float extent = 10.f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent, extent);
  Points3f p(n);
  for (auto& x : p) x = Eigen::Vector3f{u(rng), u(rng), u(rng)};  // braces: drawn left to right
  return p;
}

double distance(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return (a.cast<double>() - b.cast<double>()).norm();
}

TEST(Chamfer, MatchesANaiveDoublePrecisionSum) {
  const auto a = random_points(300, 1), b = random_points(200, 2);
  double expected = 0;
  for (const auto& x : a) {
    double best = 1e300;
    for (const auto& y : b) best = std::min(best, std::pow(distance(x, y), 2));
    expected += best;
  }
  for (const auto& y : b) {
    double best = 1e300;
    for (const auto& x : a) best = std::min(best, std::pow(distance(x, y), 2));
    expected += best;
  }
  EXPECT_NEAR(chamfer(a, b), expected, 1e-4 * expected);
  EXPECT_EQ(chamfer(a, a), 0.0);
}

TEST(Chamfer, HandComputed) {
  // A = {0, (3,0,0)}, B = {(1,0,0)}: A->B 1 + 4, B->A 1.
  const Points3f a = {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(3, 0, 0)}, b = {Eigen::Vector3f(1, 0, 0)};
  EXPECT_DOUBLE_EQ(chamfer(a, b), 6.0);
  EXPECT_TRUE(std::isinf(chamfer(a, Points3f{})));
}

TEST(Emd, EqualsTheBestOfAllPermutationsOnTinySets) {
  for (std::uint32_t seed = 0; seed < 20; ++seed) {
    const std::size_t n = 2 + seed % 6;  // 2..7 points
    const auto a = random_points(n, 100 + seed), b = random_points(n, 200 + seed);
    std::vector<int> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    double best = 1e300;
    do {
      double c = 0;
      for (std::size_t i = 0; i < n; ++i) c += distance(a[i], b[std::size_t(perm[i])]);
      best = std::min(best, c);
    } while (std::next_permutation(perm.begin(), perm.end()));
    const auto r = emd(a, b);
    EXPECT_LE(r.cost, best * (1 + 1e-4) + 1e-9) << "seed " << seed;
    EXPECT_GE(r.cost, best * (1 - 1e-6)) << "seed " << seed;
    EXPECT_LE(r.lower_bound, best * (1 + 1e-6));
  }
}

TEST(Emd, WithinItsCertifiedBoundOfTheHungarianOptimum) {
  for (std::uint32_t seed : {7u, 8u}) {
    // Clustered sets (a scan-like structure) of 300 points: a shifted, jittered copy.
    auto a = random_points(300, seed, 20.f);
    auto b = a;
    std::mt19937 rng(seed);
    std::normal_distribution<float> jitter(0.f, 0.3f);
    std::shuffle(b.begin(), b.end(), rng);
    for (auto& p : b) p += Eigen::Vector3f{0.5f + jitter(rng), jitter(rng), jitter(rng)};  // braces: in order
    std::vector<std::vector<double>> cost(a.size(), std::vector<double>(b.size()));
    for (std::size_t i = 0; i < a.size(); ++i)
      for (std::size_t j = 0; j < b.size(); ++j) cost[i][j] = distance(a[i], b[j]);
    const double optimum = oracles::hungarian_min_cost(cost);
    const auto r = emd(a, b);
    EXPECT_LE(r.cost, optimum * (1 + 1e-4));
    EXPECT_GE(r.cost, optimum * (1 - 1e-6));
    EXPECT_LE(r.lower_bound, optimum * (1 + 1e-6));
    EXPECT_LE(r.cost - r.lower_bound, 1e-4 * r.cost);
    // The assignment is a permutation and its cost is the reported one.
    std::vector<int> seen(b.size(), 0);
    double c = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      ++seen[std::size_t(r.assignment[i])];
      c += distance(a[i], b[std::size_t(r.assignment[i])]);
    }
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
    EXPECT_NEAR(c, r.cost, 1e-6 * c);
  }
}

void expect_same_auction(const Points3f& a, const Points3f& b, const std::string& what) {
  const auto ours = emd(a, b), plain = oracles::full_row_auction(a, b);
  EXPECT_EQ(ours.cost, plain.cost) << what;
  EXPECT_EQ(ours.lower_bound, plain.lower_bound) << what;
  EXPECT_EQ(ours.bids, plain.bids) << what;
  EXPECT_EQ(ours.phases, plain.phases) << what;
  EXPECT_EQ(ours.assignment, plain.assignment) << what;
}

TEST(Emd, TheKdTreeBidsAreTheFullRowAuctionsExactly) {
  // Uniform sets, a lattice and a copy with repeated points (many equal values: the ties must
  // break as a row scan breaks them), and two real KITTI scans a frame apart, every 60th point.
  expect_same_auction(random_points(700, 11), random_points(700, 12), "uniform");
  Points3f lattice, shifted;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j)
      for (int k = 0; k < 3; ++k) {
        lattice.emplace_back(float(i), float(j), float(k));
        shifted.emplace_back(float((i * 7 + 3) % 12), float(j) + 0.5f, float(k % 2));  // repeats: k = 0, 2 coincide
      }
  expect_same_auction(lattice, shifted, "lattice with repeated points");
  Points3f scans[2];
  for (int f = 0; f < 2; ++f) {
    const auto raw = data::read_bin(test::kitti_sample() / ("velodyne/00000" + std::to_string(f) + ".bin"));
    for (std::size_t p = 0; p < raw.size() && scans[f].size() < 1500; p += 60)
      scans[f].emplace_back(raw[p].x, raw[p].y, raw[p].z);
  }
  ASSERT_EQ(scans[0].size(), 1500u);
  ASSERT_EQ(scans[1].size(), 1500u);
  expect_same_auction(scans[0], scans[1], "real KITTI frames 0 and 1");
}

TEST(Emd, RefusesNonFinitePoints) {
  auto a = random_points(20, 5), b = random_points(20, 6);
  b[7].y() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(emd(a, b), Error);
  b[7].y() = std::numeric_limits<float>::infinity();
  EXPECT_THROW(emd(b, a), Error);
}

TEST(Emd, IdenticalSetsCostNothingAndSizesMustAgree) {
  const auto a = random_points(50, 3);
  auto b = a;
  std::reverse(b.begin(), b.end());
  EXPECT_NEAR(emd(a, b).cost, 0.0, 1e-6);
  EXPECT_THROW(emd(a, random_points(49, 4)), Error);
}

TEST(Jsd, HandComputed) {
  const Points3f one_cell = {Eigen::Vector3f(0.2f, 0.2f, 0.2f), Eigen::Vector3f(0.7f, 0.1f, 0.5f)};
  const Points3f other_cell = {Eigen::Vector3f(5.5f, 0.2f, 0.2f)};
  EXPECT_NEAR(jsd_voxel(one_cell, other_cell, 1.0), std::log(2.0), 1e-12);
  EXPECT_NEAR(jsd_voxel(one_cell, one_cell, 1.0), 0.0, 1e-12);
  // P = (1, 0), Q = (1/2, 1/2), M = (3/4, 1/4).
  const Points3f split = {Eigen::Vector3f(0.5f, 0.5f, 0.5f), Eigen::Vector3f(5.5f, 0.5f, 0.5f)};
  const double expected = 0.5 * (std::log(1 / 0.75) + 0.5 * std::log(0.5 / 0.75) + 0.5 * std::log(0.5 / 0.25));
  EXPECT_NEAR(jsd_voxel(one_cell, split, 1.0), expected, 1e-12);
}

TEST(Mmd, HandComputed) {
  const Points3f a = {Eigen::Vector3f(0, 0, 0)}, b = {Eigen::Vector3f(1, 2, 2)};  // |a - b| = 3
  const double sigma = 2.0;
  EXPECT_NEAR(mmd_gaussian(a, b, sigma), std::sqrt(2 - 2 * std::exp(-9 / (2 * sigma * sigma))), 1e-12);
  EXPECT_NEAR(mmd_gaussian(a, a, sigma), 0.0, 1e-12);
}

TEST(Mmd, SkippingTheTermsThatCannotCountLeavesThePlainLoopsBits) {
  // Real KITTI frames 0 and 1 (every 40th point: a whole scan's extent, 80 m), at the metric's
  // sigma of 1 m and at sigmas where no term or most terms count; uniform sets at three scales,
  // the smallest with every exp near 1, and a set that is its own neighbour (MMD 0).
  Points3f scans[2];
  for (int f = 0; f < 2; ++f) {
    const auto raw = data::read_bin(test::kitti_sample() / ("velodyne/00000" + std::to_string(f) + ".bin"));
    for (std::size_t p = 0; p < raw.size(); p += 40) scans[f].emplace_back(raw[p].x, raw[p].y, raw[p].z);
  }
  ASSERT_GT(scans[0].size(), 2000u);
  for (const double sigma : {1.0, 0.05, 30.0}) {
    EXPECT_EQ(mmd_gaussian(scans[0], scans[1], sigma), oracles::naive_mmd_gaussian(scans[0], scans[1], sigma))
        << "sigma " << sigma;
  }
  for (const float extent : {0.01f, 3.f, 200.f}) {
    const auto a = random_points(900, 21, extent), b = random_points(700, 22, extent);
    EXPECT_EQ(mmd_gaussian(a, b, 1.0), oracles::naive_mmd_gaussian(a, b, 1.0)) << "extent " << extent;
  }
  EXPECT_EQ(mmd_gaussian(scans[0], scans[0], 1.0), oracles::naive_mmd_gaussian(scans[0], scans[0], 1.0));
}

TEST(Rmse, HandComputed) {
  const Points3f a = {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 1, 1)};
  const Points3f b = {Eigen::Vector3f(3, 4, 0), Eigen::Vector3f(1, 1, 1)};
  EXPECT_NEAR(rmse(a, b), std::sqrt(25.0 / 2), 1e-12);
  EXPECT_THROW(rmse(a, Points3f{}), Error);
}

TEST(AuthorsCode, HandComputed) {
  // One row of two pixels: output (0,0,0), (1,0,0); target (0,0,0), (0,0,0).
  const std::vector<float> out = {0, 0, 0, 1, 0, 0}, target(6, 0.f);
  const NodeImageView o{out.data(), nullptr, 1, 2}, t{target.data(), nullptr, 1, 2};
  EXPECT_NEAR(authors_rmse(o, t), std::sqrt(1.0 / 6), 1e-12);  // per element, not per point
  EXPECT_NEAR(authors_chamfer(o, t), 1.0, 1e-12);              // the zeros are points too
  EXPECT_NEAR(authors_mmd({o}, {t}), 2 - 2 * std::exp(-1.0), 1e-12);
  // JSD: x channel P = softmax(0, 1), Q = (1/2, 1/2); y and z identical -> 0.
  const double e = std::exp(1.0), p0 = 1 / (1 + e), p1 = e / (1 + e);
  auto kl = [](double a0, double a1, double b0, double b1) { return a0 * std::log(a0 / b0) + a1 * std::log(a1 / b1); };
  const double m0 = (p0 + 0.5) / 2, m1 = (p1 + 0.5) / 2;
  EXPECT_NEAR(authors_jsd(o, t), 0.5 * (kl(p0, p1, m0, m1) + kl(0.5, 0.5, m0, m1)) / 3, 1e-12);
  EXPECT_NEAR(authors_jsd(o, o), 0.0, 1e-12);
  // EMD over 40 bins of [0, 1]: P has 1/6 of its mass in the last bin, Q none: the CDFs differ
  // by 1/6 over 39 bins of width 1/40.
  EXPECT_NEAR(authors_emd(o, t), 39.0 / 40 / 6, 1e-12);
}

TEST(Accumulator, AveragesScansAndUsesTheMaskInThePaperVariant) {
  std::vector<float> out = {0, 0, 0, 1, 0, 0, 9, 9, 9}, target = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  const NodeImageView o{out.data(), nullptr, 1, 3}, t{target.data(), nullptr, 1, 3};
  MetricAccumulator paper(MetricOptions{});
  paper.add(o, t, {1, 1, 0});  // the third pixel is outside the mask
  paper.add(o, o, {1, 1, 0});
  const auto m = paper.finish();
  EXPECT_NEAR(m.rmse, 0.5 * std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(m.cd, 0.5 * 1.0, 1e-9);
  EXPECT_NEAR(m.emd, 0.5 * 1.0, 1e-6);
  MetricOptions authors_options;
  authors_options.variant = parse_variant("authors-code");
  MetricAccumulator authors(authors_options);
  authors.add(o, t, {1, 1, 0});
  EXPECT_GT(authors.finish().rmse, 5.0);  // the unmasked third pixel dominates
  EXPECT_THROW(parse_variant("best"), Error);
}

TEST(Accumulator, ABatchInParallelGivesWhatItsScansGiveOneByOne) {
  // Five 8 x 16 scans of random points and masks, both variants (authors-code's MMD per batch of 2).
  constexpr int kHeight = 8, kWidth = 16, kScans = 5;
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> u(-20.f, 20.f);
  std::vector<std::vector<float>> outputs(kScans), targets(kScans);
  std::vector<std::vector<std::uint8_t>> valids(kScans);
  std::vector<NodeImageView> out_views, target_views;
  for (int k = 0; k < kScans; ++k) {
    for (int p = 0; p < 3 * kHeight * kWidth; ++p) outputs[k].push_back(u(rng)), targets[k].push_back(u(rng));
    for (int p = 0; p < kHeight * kWidth; ++p) valids[k].push_back(std::uint8_t(rng() % 4 != 0));
    out_views.push_back({outputs[k].data(), nullptr, kHeight, kWidth});
    target_views.push_back({targets[k].data(), nullptr, kHeight, kWidth});
  }
  for (const char* variant : {"paper", "authors-code"}) {
    MetricOptions options;
    options.variant = parse_variant(variant);
    options.mmd_batch = 2;
    MetricAccumulator one_by_one(options), batch(options);
    for (int k = 0; k < kScans; ++k) one_by_one.add(out_views[k], target_views[k], valids[k]);
    batch.add_batch(out_views, target_views, valids);
    ASSERT_EQ(batch.per_scan().size(), one_by_one.per_scan().size()) << variant;
    for (std::size_t k = 0; k < batch.per_scan().size(); ++k) {
      const auto &a = batch.per_scan()[k], &b = one_by_one.per_scan()[k];
      EXPECT_EQ(std::vector<double>({a.cd, a.emd, a.jsd, a.mmd, a.rmse}),
                std::vector<double>({b.cd, b.emd, b.jsd, b.mmd, b.rmse}))
          << variant << " scan " << k;
    }
    const auto a = batch.finish(), b = one_by_one.finish();
    EXPECT_EQ(std::vector<double>({a.cd, a.emd, a.jsd, a.mmd, a.rmse}),
              std::vector<double>({b.cd, b.emd, b.jsd, b.mmd, b.rmse}))
        << variant;
    EXPECT_GT(a.emd, 0.0) << variant;
  }
  MetricAccumulator accumulator(MetricOptions{});
  EXPECT_THROW(accumulator.add_batch(out_views, target_views, {valids[0]}), Error);  // counts disagree
  auto short_mask = valids;
  short_mask[3].pop_back();
  EXPECT_THROW(accumulator.add_batch(out_views, target_views, short_mask), Error);
}

}  // namespace
}  // namespace glidr::metrics
