#include "topo/persistence_h0.hpp"

#include <cblas.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace glidr::topo {
namespace {

/// Below this dimension, distances are computed on the fly (exact, and cheaper than a Gram).
constexpr int kDirectMaxDim = 8;

double exact_distance(const float* a, const float* b, int dim) {
  double sum = 0;
  for (int c = 0; c < dim; ++c) {
    const double d = double(a[c]) - double(b[c]);
    sum += d * d;
  }
  return std::sqrt(sum);
}

/// Prim's algorithm over the complete graph. `row(i)` returns a monotone function of the
/// distance from i to every j (the squared distance). Returns the tree's edges, lengths unset.
template <class RowFn>
std::vector<MstEdge> prim(int n, RowFn row) {
  std::vector<float> best(std::size_t(n), std::numeric_limits<float>::infinity());
  std::vector<std::int32_t> parent(std::size_t(n), -1);
  std::vector<char> in_tree(std::size_t(n), 0);
  std::vector<MstEdge> edges;
  edges.reserve(std::size_t(n - 1));
  int current = 0;
  in_tree[0] = 1;
  for (int step = 1; step < n; ++step) {
    const float* distances = row(current);
    int next = -1;
    float next_best = std::numeric_limits<float>::infinity();
    for (int j = 0; j < n; ++j) {
      if (in_tree[std::size_t(j)]) continue;
      if (distances[j] < best[std::size_t(j)]) {
        best[std::size_t(j)] = distances[j];
        parent[std::size_t(j)] = current;
      }
      if (best[std::size_t(j)] < next_best || next < 0) {
        next_best = best[std::size_t(j)];
        next = j;
      }
    }
    in_tree[std::size_t(next)] = 1;
    edges.push_back({parent[std::size_t(next)], next, 0.f});
    current = next;
  }
  return edges;
}

}  // namespace

double H0Result::total_persistence() const {
  double sum = 0;
  for (const auto& p : pairs) sum += p.death;
  return sum;
}

H0Result persistence_h0(const float* points, int n, int dim, const std::vector<bool>* valid) {
  // Gather the kept points, centred (the Gram route loses less precision on centred data).
  std::vector<std::int32_t> kept;
  for (int i = 0; i < n; ++i)
    if (!valid || (*valid)[std::size_t(i)]) kept.push_back(i);
  const int m = int(kept.size());
  H0Result result;
  if (m < 2) return result;
  std::vector<float> x(std::size_t(m) * std::size_t(dim));
  std::vector<double> mean(std::size_t(dim), 0.0);
  for (int i = 0; i < m; ++i)
    for (int c = 0; c < dim; ++c) mean[std::size_t(c)] += points[std::size_t(kept[std::size_t(i)]) * std::size_t(dim) + std::size_t(c)];
  for (auto& v : mean) v /= m;
  for (int i = 0; i < m; ++i)
    for (int c = 0; c < dim; ++c) {
      x[std::size_t(i) * std::size_t(dim) + std::size_t(c)] =
          float(points[std::size_t(kept[std::size_t(i)]) * std::size_t(dim) + std::size_t(c)] - mean[std::size_t(c)]);
    }

  std::vector<MstEdge> edges;
  if (dim <= kDirectMaxDim) {
    std::vector<float> buffer(static_cast<std::size_t>(m));
    edges = prim(m, [&](int i) {
      float* out = buffer.data();
      const float* a = &x[std::size_t(i) * std::size_t(dim)];
      for (int j = 0; j < m; ++j) {
        const float* b = &x[std::size_t(j) * std::size_t(dim)];
        float sum = 0;
        for (int c = 0; c < dim; ++c) sum += (a[c] - b[c]) * (a[c] - b[c]);
        out[j] = sum;
      }
      return static_cast<const float*>(out);
    });
  } else {
    // d2(i, j) = |x_i|^2 + |x_j|^2 - 2 x_i . x_j: the Gram matrix from one syrk (half an sgemm),
    // then turned into the full symmetric matrix of squared distances, block by block, so that
    // Prim reads contiguous rows.
    std::vector<float> d2(std::size_t(m) * std::size_t(m));
    cblas_ssyrk(CblasRowMajor, CblasUpper, CblasNoTrans, m, dim, 1.f, x.data(), dim, 0.f, d2.data(), m);
    std::vector<float> norm(static_cast<std::size_t>(m));
    for (int i = 0; i < m; ++i) norm[std::size_t(i)] = d2[std::size_t(i) * std::size_t(m) + std::size_t(i)];
    constexpr int kBlock = 64;
    for (int i0 = 0; i0 < m; i0 += kBlock)
      for (int j0 = i0; j0 < m; j0 += kBlock)
        for (int i = i0; i < std::min(m, i0 + kBlock); ++i)
          for (int j = std::max(i, j0); j < std::min(m, j0 + kBlock); ++j) {
            const std::size_t upper = std::size_t(i) * std::size_t(m) + std::size_t(j);
            const float value = norm[std::size_t(i)] + norm[std::size_t(j)] - 2.f * d2[upper];
            d2[upper] = value;
            d2[std::size_t(j) * std::size_t(m) + std::size_t(i)] = value;
          }
    edges = prim(m, [&](int i) { return static_cast<const float*>(&d2[std::size_t(i) * std::size_t(m)]); });
  }
  for (auto& e : edges) {
    e.length = float(exact_distance(&x[std::size_t(e.a) * std::size_t(dim)], &x[std::size_t(e.b) * std::size_t(dim)], dim));
    e.a = kept[std::size_t(e.a)];
    e.b = kept[std::size_t(e.b)];
  }
  std::sort(edges.begin(), edges.end(), [](const MstEdge& p, const MstEdge& q) { return p.length < q.length; });
  result.edges = std::move(edges);
  result.pairs.reserve(result.edges.size());
  for (const auto& e : result.edges) result.pairs.push_back({0.f, e.length});
  return result;
}

}  // namespace glidr::topo
