#include "topo/persistence_h0.hpp"

#include <cblas.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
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
/// Each step is branch-free passes that vectorise: relax every vertex against the newest tree
/// vertex, take the least key, then find the first vertex holding it. Tree vertices carry
/// an infinite penalty, so they are never relaxed or chosen; ties go to the lowest index.
template <class RowFn>
std::vector<MstEdge> prim(int n, RowFn row) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  constexpr int kLanes = 8;
  std::vector<float> key(std::size_t(n), kInf), penalty(std::size_t(n), 0.f);
  std::vector<std::int32_t> parent(std::size_t(n), -1);
  std::vector<MstEdge> edges;
  edges.reserve(std::size_t(n - 1));
  int current = 0;
  penalty[0] = kInf;
  for (int step = 1; step < n; ++step) {
    const float* __restrict distances = row(current);
    float* __restrict k = key.data();
    const float* __restrict pen = penalty.data();
    std::int32_t* __restrict par = parent.data();
    for (int j = 0; j < n; ++j) {  // arithmetic instead of branches: this vectorises
      const float d = distances[j] + pen[j];
      const std::int32_t closer = d < k[j];
      par[j] += closer * (current - par[j]);
      k[j] = std::min(k[j], d);
    }
    float least[kLanes];
    std::fill_n(least, kLanes, kInf);
    int j = 0;
    for (; j + kLanes <= n; j += kLanes)
      for (int l = 0; l < kLanes; ++l) least[l] = std::min(least[l], k[j + l]);
    for (; j < n; ++j) least[0] = std::min(least[0], k[j]);
    const float minimum = *std::min_element(least, least + kLanes);
    int next = 0;
    while (next < n && (pen[next] != 0.f || !(k[next] <= minimum))) ++next;
    if (next == n)  // every key infinite (overflowing distances): take the first vertex outside
      next = int(std::find(penalty.begin(), penalty.end(), 0.f) - penalty.begin());
    penalty[std::size_t(next)] = kInf;
    k[next] = kInf;
    edges.push_back({parent[std::size_t(next)] < 0 ? current : parent[std::size_t(next)], next, 0.f});
    current = next;
  }
  return edges;
}

/// The full symmetric matrix of squared distances, [m, m] row-major, from the upper triangle of
/// the Gram matrix (diagonal included) that `gram` holds: d2(i, j) = |x_i|^2 + |x_j|^2 - 2 x_i . x_j.
/// Block by block: each upper block is finished in place and transposed through a small buffer,
/// so the lower block is written in contiguous rows (a column-wise write strides 4 m bytes and
/// misses the cache and TLB on every element).
void gram_to_squared_distances(float* gram, int m) {
  constexpr int kBlock = 64;
  std::vector<float> norm(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i) norm[std::size_t(i)] = gram[std::size_t(i) * std::size_t(m) + std::size_t(i)];
  std::vector<float> transposed(std::size_t(kBlock) * kBlock);
  const auto at = [&](int i, int j) -> float& { return gram[std::size_t(i) * std::size_t(m) + std::size_t(j)]; };
  for (int i0 = 0; i0 < m; i0 += kBlock) {
    const int i1 = std::min(m, i0 + kBlock);
    for (int j0 = i0; j0 < m; j0 += kBlock) {
      const int j1 = std::min(m, j0 + kBlock), rows = i1 - i0;
      for (int i = i0; i < i1; ++i)
        for (int j = std::max(i, j0); j < j1; ++j) {
          const float value = norm[std::size_t(i)] + norm[std::size_t(j)] - 2.f * at(i, j);
          at(i, j) = value;
          transposed[std::size_t(j - j0) * std::size_t(rows) + std::size_t(i - i0)] = value;
        }
      for (int j = j0; j < j1; ++j) {
        const int end = std::min(i1, j);  // strictly below the diagonal
        if (end > i0) std::copy_n(&transposed[std::size_t(j - j0) * std::size_t(rows)], end - i0, &at(j, i0));
      }
    }
  }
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
    for (int c = 0; c < dim; ++c)
      mean[std::size_t(c)] += points[std::size_t(kept[std::size_t(i)]) * std::size_t(dim) + std::size_t(c)];
  for (auto& v : mean) v /= m;
  for (int i = 0; i < m; ++i)
    for (int c = 0; c < dim; ++c) {
      x[std::size_t(i) * std::size_t(dim) + std::size_t(c)] =
          float(points[std::size_t(kept[std::size_t(i)]) * std::size_t(dim) + std::size_t(c)] - mean[std::size_t(c)]);
    }

  std::vector<MstEdge> edges;
  if (dim <= kDirectMaxDim) {
    // Coordinates by column, so that each row of distances is a loop over points that vectorises.
    std::vector<float> columns(x.size()), buffer(static_cast<std::size_t>(m));
    for (int i = 0; i < m; ++i)
      for (int c = 0; c < dim; ++c)
        columns[std::size_t(c) * std::size_t(m) + std::size_t(i)] =
            x[std::size_t(i) * std::size_t(dim) + std::size_t(c)];
    edges = prim(m, [&](int i) {
      float* __restrict out = buffer.data();
      std::fill_n(out, m, 0.f);
      for (int c = 0; c < dim; ++c) {
        const float* __restrict column = &columns[std::size_t(c) * std::size_t(m)];
        const float a = column[i];
        for (int j = 0; j < m; ++j) out[j] += (a - column[j]) * (a - column[j]);
      }
      return static_cast<const float*>(out);
    });
  } else {
    // The Gram matrix from one syrk (half an sgemm), then the squared distances, so that Prim
    // reads contiguous rows. Left uninitialised: syrk writes every element Prim reads.
    std::unique_ptr<float[]> d2(new float[std::size_t(m) * std::size_t(m)]);
    cblas_ssyrk(CblasRowMajor, CblasUpper, CblasNoTrans, m, dim, 1.f, x.data(), dim, 0.f, d2.get(), m);
    gram_to_squared_distances(d2.get(), m);
    edges = prim(m, [&](int i) { return static_cast<const float*>(d2.get() + std::size_t(i) * std::size_t(m)); });
  }
  for (auto& e : edges) {
    e.length =
        float(exact_distance(&x[std::size_t(e.a) * std::size_t(dim)], &x[std::size_t(e.b) * std::size_t(dim)], dim));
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
