// The leaf-tiled Gram route of the kNN (model/feature_knn.hpp) against a brute-force oracle, on
// features shaped like the network's (a smooth function of a 2-D scan surface, where most leaf
// pairs are skipped) and on adversarial ones: exact ties, invalid rows, fewer valid rows than k.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "model/feature_knn.hpp"

namespace glidr::model {
namespace {

/// Features [n, dim] of an n-node "scan": a smooth map of a height x width image grid, each
/// channel a random sinusoid of the pixel's (row, column), as the network's layers make of
/// neighbouring pixels.
std::vector<float> smooth_features(int height, int width, int dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> frequency(0.01f, 0.1f), phase(0.f, 6.283f);
  std::vector<float> f(std::size_t(height) * width * dim);
  for (int c = 0; c < dim; ++c) {
    const float a = frequency(rng), b = frequency(rng), p = phase(rng);
    for (int r = 0; r < height; ++r)
      for (int q = 0; q < width; ++q) f[(std::size_t(r) * width + q) * dim + c] = std::sin(a * r + b * q + p);
  }
  return f;
}

/// The squared distance of rows i and j, in double.
double distance(const std::vector<float>& f, int dim, int i, int j) {
  double d = 0;
  for (int c = 0; c < dim; ++c) d += std::pow(double(f[std::size_t(i) * dim + c]) - f[std::size_t(j) * dim + c], 2);
  return d;
}

/// The k smallest squared distances of row i to the valid points, in double, ascending.
std::vector<double> brute_force_distances(const std::vector<float>& f, const std::vector<char>& valid, int dim, int i,
                                          int k) {
  const int n = int(f.size()) / dim;
  std::vector<double> all;
  for (int j = 0; j < n; ++j)
    if (valid.empty() || valid[std::size_t(j)]) all.push_back(distance(f, dim, i, j));
  std::sort(all.begin(), all.end());
  all.resize(std::size_t(k));
  return all;
}

TEST(FeatureKnn, SmoothScanFeaturesMatchBruteForceAndSkipMostOfTheGramMatrix) {
  const int height = 64, width = 128, n = height * width, k = 20;
  for (int dim : {16, 64}) {
    const auto f = smooth_features(height, width, dim, unsigned(dim));
    std::vector<char> valid(std::size_t(n), 1);
    for (int i = 0; i < n; i += 5) valid[std::size_t(i)] = 0;  // a fifth of the pixels without a return
    std::vector<std::int32_t> out(std::size_t(n) * k);
    FeatureKnnStats stats;
    feature_knn(f.data(), reinterpret_cast<const bool*>(valid.data()), n, dim, k, out.data(), &stats);
    for (int i = 0; i < n; i += 97) {
      const auto expected = brute_force_distances(f, valid, dim, i, k);
      for (int t = 0; t < k; ++t) {
        const int j = out[std::size_t(i) * k + t];
        ASSERT_TRUE(valid[std::size_t(j)]) << dim << "-d row " << i << " rank " << t;
        EXPECT_NEAR(distance(f, dim, i, j), expected[std::size_t(t)], 1e-4 * (1 + expected[std::size_t(t)]))
            << dim << "-d row " << i << " rank " << t;
      }
    }
    // The point of the route: on such features most of the n^2 products are never computed
    // (the symmetric all-pairs route computes half of them).
    EXPECT_LT(double(stats.gram_entries), 0.25 * double(n) * n)
        << dim << "-d: " << double(stats.gram_entries) / (double(n) * n);
    EXPECT_GT(stats.gram_entries, 0);
  }
}

TEST(FeatureKnn, TheSameRowsOnOneThreadAndOnTwo) {
  const int n = 3000, dim = 24, k = 12;
  const auto f = smooth_features(30, 100, dim, 3);
  std::vector<std::int32_t> one(std::size_t(n) * k), two(std::size_t(n) * k);
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    feature_knn(f.data(), nullptr, n, dim, k, one.data());
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    feature_knn(f.data(), nullptr, n, dim, k, two.data());
  }
  EXPECT_EQ(one, two);
}

TEST(FeatureKnn, ExactTiesGoToTheLowerIndexAcrossLeaves) {
  // Three copies of each of 400 integer points in 5-d (every product exact, so the copies'
  // scores are equal to the bit), spread over many leaves: each row's 3 nearest are its copies,
  // in index order, whichever leaves they fell in.
  const int points = 400, copies = 3, n = points * copies, dim = 5;
  std::vector<float> f(std::size_t(n) * dim);
  for (int j = 0; j < n; ++j) {
    const int p = j % points;
    const int coordinates[dim] = {p % 7, (p / 7) % 8, p / 56, (p * 3) % 5, (p / 5) % 4};
    for (int c = 0; c < dim; ++c) f[std::size_t(j) * dim + c] = float(coordinates[c]);
  }
  std::vector<std::int32_t> out(std::size_t(n) * copies);
  feature_knn(f.data(), nullptr, n, dim, copies, out.data());
  for (int i = 0; i < n; i += 7)
    for (int t = 0; t < copies; ++t)
      EXPECT_EQ(out[std::size_t(i) * copies + t], i % points + points * t) << "row " << i;
}

TEST(FeatureKnn, FewerValidRowsThanKFillWithInvalidOnesByIndex) {
  // 2 valid rows of 500 and k = 4: every row holds the two valid ones, then invalid rows 0 and 1
  // (none of the leaves may be skipped then).
  const int n = 500, dim = 8, k = 4;
  const auto f = smooth_features(5, 100, dim, 9);
  std::vector<char> valid(std::size_t(n), 0);
  valid[123] = valid[456] = 1;
  std::vector<std::int32_t> out(std::size_t(n) * k);
  feature_knn(f.data(), reinterpret_cast<const bool*>(valid.data()), n, dim, k, out.data());
  for (int i = 0; i < n; i += 11) {
    std::vector<std::int32_t> first(out.begin() + std::ptrdiff_t(i) * k, out.begin() + std::ptrdiff_t(i) * k + 2);
    std::sort(first.begin(), first.end());
    EXPECT_EQ(first, (std::vector<std::int32_t>{123, 456})) << "row " << i;
    EXPECT_EQ(out[std::size_t(i) * k + 2], 0);
    EXPECT_EQ(out[std::size_t(i) * k + 3], 1);
  }
}

TEST(FeatureKnn, RowsOfEqualFeaturesAndAFarOutlier) {
  // Half the rows at one point (a scan's invalid pixels, all at the origin) and one valid row far
  // away: the bisection of equal rows and a leaf whose ball is a point still give exact rows.
  const int n = 700, dim = 6, k = 5;
  auto f = smooth_features(7, 100, dim, 4);
  std::vector<char> valid(std::size_t(n), 1);
  for (int i = 0; i < n; i += 2) {
    std::fill_n(&f[std::size_t(i) * dim], dim, 0.f);
    valid[std::size_t(i)] = 0;
  }
  std::fill_n(&f[std::size_t(1) * dim], dim, 1e3f);
  std::vector<std::int32_t> out(std::size_t(n) * k);
  feature_knn(f.data(), reinterpret_cast<const bool*>(valid.data()), n, dim, k, out.data());
  for (int i = 0; i < n; i += 3) {
    const auto expected = brute_force_distances(f, valid, dim, i, k);
    for (int t = 0; t < k; ++t) {
      const int j = out[std::size_t(i) * k + t];
      ASSERT_TRUE(valid[std::size_t(j)]) << "row " << i << " rank " << t;
      EXPECT_NEAR(distance(f, dim, i, j), expected[std::size_t(t)], 1e-4 * (1 + expected[std::size_t(t)]))
          << "row " << i << " rank " << t;
    }
  }
}

}  // namespace
}  // namespace glidr::model
