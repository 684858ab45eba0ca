// Exact H0 persistence against GUDHI's Rips persistence and against brute force.
#include <random>

#include "data/kitti.hpp"
#include "oracles/gudhi_h0.hpp"
#include "test_util.hpp"
#include "topo/persistence_h0.hpp"

namespace glidr::topo {
namespace {

std::vector<float> random_points(int n, int dim, std::uint64_t seed, float spread = 1.f) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.f, spread);
  std::vector<float> points(std::size_t(n) * std::size_t(dim));
  for (auto& v : points) v = normal(rng);
  return points;
}

void expect_matches_gudhi(const std::vector<float>& points, int n, int dim) {
  const auto ours = persistence_h0(points.data(), n, dim);
  const auto theirs = test::gudhi_h0_deaths(points.data(), n, dim);
  ASSERT_EQ(ours.pairs.size(), std::size_t(n - 1));
  ASSERT_EQ(theirs.size(), std::size_t(n - 1));
  for (std::size_t k = 0; k < theirs.size(); ++k) {
    EXPECT_EQ(ours.pairs[k].birth, 0.f);
    ASSERT_NEAR(ours.pairs[k].death, theirs[k], 1e-5 * theirs[k] + 1e-7)
        << "death " << k << " of " << n << " in " << dim << "-d";
  }
}

TEST(PersistenceH0, MatchesGudhiInTwoAndThreeDimensions) {
  expect_matches_gudhi(random_points(300, 2, 1), 300, 2);
  expect_matches_gudhi(random_points(300, 3, 2, 10.f), 300, 3);
}

TEST(PersistenceH0, MatchesGudhiIn128And512Dimensions) {
  expect_matches_gudhi(random_points(200, 128, 3), 200, 128);
  expect_matches_gudhi(random_points(200, 512, 4), 200, 512);
}

TEST(PersistenceH0, MatchesGudhiWithCoincidentPoints) {
  // Every point twice (zero deaths, exact ties in Prim's keys), over several Gram blocks.
  auto points = random_points(150, 128, 5);
  points.insert(points.end(), points.begin(), points.end());
  const auto ours = persistence_h0(points.data(), 300, 128);
  const auto theirs = test::gudhi_h0_deaths(points.data(), 300, 128);  // GUDHI omits empty pairs
  ASSERT_EQ(ours.pairs.size(), 299u);
  ASSERT_EQ(theirs.size(), 149u);
  for (std::size_t k = 0; k < 150; ++k) EXPECT_EQ(ours.pairs[k].death, 0.f) << k;
  for (std::size_t k = 0; k < theirs.size(); ++k)
    EXPECT_NEAR(ours.pairs[150 + k].death, theirs[k], 1e-5 * theirs[k]) << "death " << k;
}

TEST(PersistenceH0, OverflowingSquaredDistancesStillGiveASpanningTree) {
  // Squared distances overflow float (every key infinite): the tree is still spanning, and its
  // lengths are recomputed in double.
  const std::vector<float> points = {0, 0, 0, 3e19f, 0, 0, 0, 3e19f, 0};
  const auto h0 = persistence_h0(points.data(), 3, 3);
  ASSERT_EQ(h0.edges.size(), 2u);
  std::vector<int> degree(3);
  for (const auto& e : h0.edges) ++degree[std::size_t(e.a)], ++degree[std::size_t(e.b)];
  EXPECT_EQ(degree[0] + degree[1] + degree[2], 4);
  for (int d : degree) EXPECT_GE(d, 1);
  for (const auto& e : h0.edges) EXPECT_TRUE(std::isfinite(e.length) && e.length > 2.9e19f) << e.length;
}

TEST(PersistenceH0, MatchesGudhiOnRealScanSubsets) {
  const auto scan = data::read_bin(test::kitti_sample() / "velodyne/000000.bin");
  for (std::size_t start : {std::size_t(0), std::size_t(60000)}) {
    std::vector<float> points;
    for (std::size_t i = start; i < start + 400 * 37; i += 37) {  // a spread-out subset, metres
      points.insert(points.end(), {scan[i].x, scan[i].y, scan[i].z});
    }
    expect_matches_gudhi(points, 400, 3);
  }
}

TEST(PersistenceH0, EdgesFormASpanningTreeWhoseLengthsAreTheDeaths) {
  const int n = 500, dim = 16;
  const auto points = random_points(n, dim, 9);
  const auto h0 = persistence_h0(points.data(), n, dim);
  ASSERT_EQ(h0.edges.size(), std::size_t(n - 1));
  std::vector<int> root(n);
  for (int i = 0; i < n; ++i) root[std::size_t(i)] = i;
  auto find = [&](int i) {
    while (root[std::size_t(i)] != i) i = root[std::size_t(i)] = root[std::size_t(root[std::size_t(i)])];
    return i;
  };
  double total = 0;
  for (std::size_t k = 0; k < h0.edges.size(); ++k) {
    const auto& e = h0.edges[k];
    ASSERT_NE(find(e.a), find(e.b)) << "edge " << k << " closes a cycle";
    root[std::size_t(find(e.a))] = find(e.b);
    double d = 0;
    for (int c = 0; c < dim; ++c) {
      const double diff = points[std::size_t(e.a * dim + c)] - points[std::size_t(e.b * dim + c)];
      d += diff * diff;
    }
    EXPECT_NEAR(e.length, std::sqrt(d), 1e-5 * std::sqrt(d));
    EXPECT_EQ(h0.pairs[k].death, e.length);
    total += e.length;
  }
  EXPECT_NEAR(h0.total_persistence(), total, 1e-6 * total);
}

TEST(PersistenceH0, InvalidPointsAreLeftOutAndTinySetsHaveNoPairs) {
  const std::vector<float> points = {0, 0, 0, 1, 0, 0, 100, 100, 100, 3, 0, 0};
  const std::vector<bool> valid = {true, true, false, true};
  const auto h0 = persistence_h0(points.data(), 4, 3, &valid);
  ASSERT_EQ(h0.pairs.size(), 2u);
  EXPECT_FLOAT_EQ(h0.pairs[0].death, 1.f);
  EXPECT_FLOAT_EQ(h0.pairs[1].death, 2.f);
  EXPECT_EQ(h0.edges[1].b == 3 || h0.edges[1].a == 3, true);
  EXPECT_TRUE(persistence_h0(points.data(), 1, 3).pairs.empty());
}

}  // namespace
}  // namespace glidr::topo
