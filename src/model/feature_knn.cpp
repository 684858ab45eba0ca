#include "model/feature_knn.hpp"

#include <cblas.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>
#include <vector>

#include "model/top_k.hpp"

namespace glidr::model {
namespace {

constexpr int kLeafRows = 128;  // a leaf's rows at most: one Gram tile is kLeafRows^2 floats

constexpr int kSubspace = 16;  // dimensions the tree is built in

/// The points in leaf order: the rows of leaf l are [first[l], first[l + 1]) of `points`.
struct Leaves {
  std::vector<float> points;      // [n, dim] centred on the valid mean, leaf order
  std::vector<std::int32_t> ids;  // [n] each row's index in the caller's order
  std::vector<int> first;         // [leaves + 1]
};

/// Fixed row ranges of n rows (not the thread count): reductions over them add up in the same
/// order on any machine.
std::vector<std::pair<int, int>> row_chunks(int n) {
  constexpr int kChunkRows = 512;
  std::vector<std::pair<int, int>> chunks;
  for (int first = 0; first < n; first += kChunkRows) chunks.push_back({first, std::min(n, first + kChunkRows)});
  return chunks;
}

/// The coordinates [n, r] of the centred points g [n, dim] in an orthonormal basis of their
/// dominant r-dimensional subspace (r = min(dim, kSubspace)): one power step of a randomised
/// range finder, Q = orth(g^T g Omega) with a fixed Omega, then g Q. Where the tree splits.
std::vector<float> dominant_coordinates(const std::vector<float>& g, int n, int dim, int& r) {
  r = std::min(dim, kSubspace);
  std::vector<float> omega(std::size_t(dim) * r), y(std::size_t(n) * r), q(std::size_t(dim) * r, 0.f);
  std::uint32_t state = 2463534242u;  // xorshift: the same Omega on every machine
  for (auto& v : omega) {
    state ^= state << 13, state ^= state >> 17, state ^= state << 5;
    v = float(state) / 4294967296.f - 0.5f;
  }
  // y = g Omega [n, r], then q = g^T y [dim, r], summed over fixed row chunks in order.
  const auto chunks = row_chunks(n);
  std::vector<float> partial(chunks.size() * dim * r);
  tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
    const int first = chunks[c].first, rows = chunks[c].second - first;
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, rows, r, dim, 1.f, &g[std::size_t(first) * dim], dim,
                omega.data(), r, 0.f, &y[std::size_t(first) * r], r);
    cblas_sgemm(CblasRowMajor, CblasTrans, CblasNoTrans, dim, r, rows, 1.f, &g[std::size_t(first) * dim], dim,
                &y[std::size_t(first) * r], r, 0.f, &partial[c * dim * r], r);
  });
  for (std::size_t c = 0; c < chunks.size(); ++c)
    for (std::size_t e = 0; e < q.size(); ++e) q[e] += partial[c * dim * r + e];
  for (int c = 0; c < r; ++c) {  // Gram-Schmidt on the columns of q [dim, r], twice for stability
    for (int pass = 0; pass < 2; ++pass)
      for (int p = 0; p < c; ++p) {
        double dot = 0;
        for (int d = 0; d < dim; ++d) dot += double(q[std::size_t(d) * r + c]) * q[std::size_t(d) * r + p];
        for (int d = 0; d < dim; ++d) q[std::size_t(d) * r + c] -= float(dot) * q[std::size_t(d) * r + p];
      }
    double norm = 0;
    for (int d = 0; d < dim; ++d) norm += double(q[std::size_t(d) * r + c]) * q[std::size_t(d) * r + c];
    const float scale = norm > 0 ? float(1.0 / std::sqrt(norm)) : 0.f;  // a degenerate column adds nothing
    for (int d = 0; d < dim; ++d) q[std::size_t(d) * r + c] *= scale;
  }
  tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {  // y = g q
    const int first = chunks[c].first, rows = chunks[c].second - first;
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, rows, r, dim, 1.f, &g[std::size_t(first) * dim], dim,
                q.data(), r, 0.f, &y[std::size_t(first) * r], r);
  });
  return y;
}

/// Splits order[begin, end) at the median of the points' projections (coordinates x [n, r]) on
/// the block's principal direction (two power iterations from the axis of widest spread), and so
/// on down to leaves of at most kLeafRows: points near in feature space end near in order.
void bisect(const std::vector<float>& x, int r, std::vector<std::int32_t>& order, int begin, int end,
            std::vector<int>& leaf_ends) {
  const int m = end - begin;
  if (m <= kLeafRows) {
    leaf_ends.push_back(end);
    return;
  }
  const auto row = [&](int i) { return &x[std::size_t(order[std::size_t(begin + i)]) * r]; };
  float mean[kSubspace] = {}, spread[kSubspace] = {}, v[kSubspace] = {}, w[kSubspace];
  for (int i = 0; i < m; ++i)
    for (int c = 0; c < r; ++c) mean[c] += row(i)[c];
  for (int c = 0; c < r; ++c) mean[c] /= float(m);
  for (int i = 0; i < m; ++i)
    for (int c = 0; c < r; ++c) spread[c] += (row(i)[c] - mean[c]) * (row(i)[c] - mean[c]);
  v[std::max_element(spread, spread + r) - spread] = 1.f;
  std::vector<float> u(static_cast<std::size_t>(m));
  const auto project = [&] {
    for (int i = 0; i < m; ++i) {
      float p = 0.f;
      for (int c = 0; c < r; ++c) p += (row(i)[c] - mean[c]) * v[c];
      u[std::size_t(i)] = p;
    }
  };
  for (int iteration = 0; iteration < 2; ++iteration) {  // v <- Cov v / |Cov v|
    project();
    std::fill_n(w, r, 0.f);
    for (int i = 0; i < m; ++i)
      for (int c = 0; c < r; ++c) w[c] += u[std::size_t(i)] * (row(i)[c] - mean[c]);
    double norm = 0;
    for (int c = 0; c < r; ++c) norm += double(w[c]) * w[c];
    if (!(norm > 0)) break;  // a block of equal points: any split will do
    for (int c = 0; c < r; ++c) v[c] = float(w[c] / std::sqrt(norm));
  }
  project();
  std::vector<int> by_projection(static_cast<std::size_t>(m));
  std::iota(by_projection.begin(), by_projection.end(), 0);
  const int half = m / 2;
  std::nth_element(by_projection.begin(), by_projection.begin() + half, by_projection.end(), [&](int a, int b) {
    return u[std::size_t(a)] < u[std::size_t(b)] || (u[std::size_t(a)] == u[std::size_t(b)] && a < b);
  });
  std::vector<std::int32_t> block(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i) block[std::size_t(i)] = order[std::size_t(begin + by_projection[std::size_t(i)])];
  std::copy(block.begin(), block.end(), order.begin() + begin);
  // The halves touch disjoint parts of `order`: large ones in parallel, their leaves in order.
  std::vector<int> right_ends;
  if (m >= 8 * kLeafRows) {
    tbb::parallel_invoke([&] { bisect(x, r, order, begin, begin + half, leaf_ends); },
                         [&] { bisect(x, r, order, begin + half, end, right_ends); });
  } else {
    bisect(x, r, order, begin, begin + half, leaf_ends);
    bisect(x, r, order, begin + half, end, right_ends);
  }
  leaf_ends.insert(leaf_ends.end(), right_ends.begin(), right_ends.end());
}

/// Offers `count` columns to a row: score(t) = column_term[t] - 2 gram[t], which ranks the
/// columns by squared distance (|g_i|^2 is the same for the whole row), under their ids.
void offer(TopK& row, const float* gram, const float* column_term, const std::int32_t* ids, int count) {
  float score[kLeafRows];
  for (int t = 0; t < count; ++t) score[t] = column_term[t] - 2.f * gram[t];
  constexpr int kChunk = 16;
  for (int c0 = 0; c0 < count; c0 += kChunk) {
    const int c1 = std::min(count, c0 + kChunk);
    // Most chunks hold nothing within the k-th score so far: a vectorised count skips them.
    const float bound = row.bound();
    int within = 0;
    for (int t = c0; t < c1; ++t) within += score[t] <= bound;
    if (within == 0) continue;
    for (int t = c0; t < c1; ++t) row.offer(score[t], ids[t]);
  }
}

/// The leaf pairs (I <= J) in rounds whose pairs share no leaf, so that one round's pairs update
/// disjoint rows in parallel: the diagonal first (each row's own leaf gives it a k-th distance),
/// then the others nearest first (by the smaller gap between them), each in the first round
/// after the last ones of both of its leaves. The far pairs come last, when the rows' k-th
/// distances are tight and the pairs are mostly skipped.
std::vector<std::vector<std::pair<int, int>>> schedule(const std::vector<float>& gap, const std::vector<int>& first,
                                                       int leaves) {
  std::vector<float> leaf_gap(std::size_t(leaves) * leaves,
                              std::numeric_limits<float>::infinity());  // [I, J]: min over I's rows
  for (int I = 0; I < leaves; ++I)
    for (int r = first[std::size_t(I)]; r < first[std::size_t(I) + 1]; ++r)
      for (int J = 0; J < leaves; ++J)
        leaf_gap[std::size_t(I) * leaves + J] =
            std::min(leaf_gap[std::size_t(I) * leaves + J], gap[std::size_t(r) * leaves + J]);
  std::vector<std::tuple<float, int, int>> pairs;
  for (int I = 0; I < leaves; ++I)
    for (int J = I + 1; J < leaves; ++J)
      pairs.emplace_back(std::min(leaf_gap[std::size_t(I) * leaves + J], leaf_gap[std::size_t(J) * leaves + I]), I, J);
  std::sort(pairs.begin(), pairs.end());
  std::vector<std::vector<std::pair<int, int>>> rounds(1);
  for (int I = 0; I < leaves; ++I) rounds[0].push_back({I, I});
  std::vector<std::size_t> next_free(std::size_t(leaves), 1);  // the first round after a leaf's last
  for (const auto& [g, I, J] : pairs) {
    const std::size_t r = std::max(next_free[std::size_t(I)], next_free[std::size_t(J)]);
    if (r == rounds.size()) rounds.emplace_back();
    rounds[r].push_back({I, J});
    next_free[std::size_t(I)] = next_free[std::size_t(J)] = r + 1;
  }
  return rounds;
}

}  // namespace

void feature_knn(const float* points, const bool* valid, int n, int dim, int k, std::int32_t* out,
                 FeatureKnnStats* stats) {
  const auto is_valid = [&](std::int32_t i) { return !valid || valid[i]; };
  const auto chunks = row_chunks(n);
  // Centred on the valid mean: the same distances, and smaller norms to cancel in the scores.
  std::vector<double> partial(chunks.size() * dim, 0.0), mean(std::size_t(dim), 0.0);
  std::vector<int> partial_count(chunks.size(), 0);
  tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
    double* sum = &partial[c * dim];
    for (int i = chunks[c].first; i < chunks[c].second; ++i) {
      if (!is_valid(i)) continue;
      ++partial_count[c];
      for (int d = 0; d < dim; ++d) sum[d] += points[std::size_t(i) * dim + d];
    }
  });
  int valid_count = 0;
  for (std::size_t c = 0; c < chunks.size(); ++c) {
    valid_count += partial_count[c];
    for (int d = 0; d < dim; ++d) mean[std::size_t(d)] += partial[c * dim + d];
  }
  for (auto& v : mean) v /= std::max(1, valid_count);
  std::vector<float> centred(std::size_t(n) * dim);
  tbb::parallel_for(0, n, [&](int i) {
    for (int d = 0; d < dim; ++d)
      centred[std::size_t(i) * dim + d] = float(points[std::size_t(i) * dim + d] - mean[std::size_t(d)]);
  });

  Leaves t;
  t.ids.resize(static_cast<std::size_t>(n));
  std::iota(t.ids.begin(), t.ids.end(), 0);
  {
    int r = 0;
    const auto x = dominant_coordinates(centred, n, dim, r);
    std::vector<int> ends;
    bisect(x, r, t.ids, 0, n, ends);
    t.first.push_back(0);
    t.first.insert(t.first.end(), ends.begin(), ends.end());
  }
  const int leaves = int(t.first.size()) - 1;
  // In leaf order: the rows, |g_i|^2, and the column term of the scores (invalid rows 1e30,
  // behind every valid one and equal among themselves, so that they come by index).
  t.points.resize(std::size_t(n) * dim);
  std::vector<float> norm(static_cast<std::size_t>(n)), column_term(static_cast<std::size_t>(n));
  tbb::parallel_for(0, n, [&](int i) {
    float* row = &t.points[std::size_t(i) * dim];
    std::copy_n(&centred[std::size_t(t.ids[std::size_t(i)]) * dim], dim, row);
    float s = 0.f;
    for (int d = 0; d < dim; ++d) s += row[d] * row[d];
    norm[std::size_t(i)] = s;
    column_term[std::size_t(i)] = s + (is_valid(t.ids[std::size_t(i)]) ? 0.f : 1e30f);
  });
  float largest_norm = 0.f;
  for (int i = 0; i < n; ++i)
    if (is_valid(t.ids[std::size_t(i)])) largest_norm = std::max(largest_norm, norm[std::size_t(i)]);
  // Each leaf's ball around the centroid of its valid rows (radius -1: it has none).
  std::vector<float> centroid(std::size_t(leaves) * dim, 0.f), radius(std::size_t(leaves), -1.f),
      centroid_norm(std::size_t(leaves), 0.f);
  tbb::parallel_for(0, leaves, [&](int l) {
    float* c = &centroid[std::size_t(l) * dim];
    int count = 0;
    for (int i = t.first[std::size_t(l)]; i < t.first[std::size_t(l) + 1]; ++i) {
      if (!is_valid(t.ids[std::size_t(i)])) continue;
      ++count;
      for (int d = 0; d < dim; ++d) c[d] += t.points[std::size_t(i) * dim + d];
    }
    if (count == 0) return;
    for (int d = 0; d < dim; ++d) c[d] /= float(count);
    float reach = 0.f;
    for (int i = t.first[std::size_t(l)]; i < t.first[std::size_t(l) + 1]; ++i) {
      if (!is_valid(t.ids[std::size_t(i)])) continue;
      const float* row = &t.points[std::size_t(i) * dim];
      float s = 0.f;
      for (int d = 0; d < dim; ++d) s += (row[d] - c[d]) * (row[d] - c[d]);
      reach = std::max(reach, s);
    }
    radius[std::size_t(l)] = std::sqrt(reach);
    for (int d = 0; d < dim; ++d) centroid_norm[std::size_t(l)] += c[d] * c[d];
  });
  // gap[i, l]: no valid row of leaf l is nearer to row i than this (the triangle inequality over
  // the ball; <= 0 where the ball holds the row). [n, leaves].
  std::vector<float> gap(std::size_t(n) * leaves);
  tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
    const int first = chunks[c].first, rows = chunks[c].second - first;
    float* g = &gap[std::size_t(first) * leaves];
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, rows, leaves, dim, -2.f, &t.points[std::size_t(first) * dim],
                dim, centroid.data(), dim, 0.f, g, leaves);
    for (int i = 0; i < rows; ++i)
      for (int l = 0; l < leaves; ++l) {
        float& v = g[std::size_t(i) * leaves + l];
        v = radius[std::size_t(l)] < 0.f
                ? std::numeric_limits<float>::infinity()
                : std::sqrt(std::max(0.f, v + norm[std::size_t(first + i)] + centroid_norm[std::size_t(l)])) -
                      radius[std::size_t(l)];
      }
  });
  // Skipping needs k valid rows to exist (else invalid ones fill the rows, by index, from any
  // leaf). A margin of 1e-5 |g|^2_max in squared distance, far above the float rounding of the
  // scores and of the gaps, keeps a skipped leaf's rows out of reach also as computed.
  const bool skip = valid_count >= k;
  const float margin = 1e-5f * largest_norm + std::numeric_limits<float>::min();
  std::vector<std::uint64_t> keys(std::size_t(n) * k);
  std::vector<TopK> rows(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) rows[std::size_t(r)] = TopK(&keys[std::size_t(r) * k], k);
  // Beyond reach: every distance from row r to a leaf at gap g exceeds the row's k-th so far.
  const auto out_of_reach = [&](float g, int r) {
    return skip && g > 0.f && rows[std::size_t(r)].full() &&
           g * g > rows[std::size_t(r)].bound() + norm[std::size_t(r)] + margin;
  };
  // Wanted: the rows of leaf I (positions in `wanted`, their count returned) that leaf J can reach.
  const auto reachable_rows = [&](int I, int J, int* wanted) {
    int count = 0;
    for (int r = t.first[std::size_t(I)]; r < t.first[std::size_t(I) + 1]; ++r)
      if (!out_of_reach(gap[std::size_t(r) * leaves + J], r)) wanted[count++] = r;
    return count;
  };
  std::atomic<std::int64_t> entries{0};  // Gram entries computed

  for (const auto& round : schedule(gap, t.first, leaves)) {
    tbb::parallel_for(std::size_t(0), round.size(), [&](std::size_t p) {
      const auto [I, J] = round[p];
      const int i0 = t.first[std::size_t(I)], ni = t.first[std::size_t(I) + 1] - i0;
      const int j0 = t.first[std::size_t(J)], nj = t.first[std::size_t(J) + 1] - j0;
      thread_local std::vector<float> tile, gathered;
      tile.resize(std::size_t(kLeafRows) * kLeafRows);
      gathered.resize(std::size_t(kLeafRows) * dim);
      int from_i[kLeafRows], from_j[kLeafRows];
      const int wi = reachable_rows(I, J, from_i), wj = I == J ? 0 : reachable_rows(J, I, from_j);
      if (wi + wj == 0) return;
      // One tile serves both leaves' rows; where few rows want it, the products of those rows
      // alone (gathered) cost less.
      if (I == J || std::int64_t(wi) * nj + std::int64_t(wj) * ni >= std::int64_t(ni) * nj) {
        // tile[ni, nj] = g_I g_J^T
        cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, ni, nj, dim, 1.f, &t.points[std::size_t(i0) * dim], dim,
                    &t.points[std::size_t(j0) * dim], dim, 0.f, tile.data(), nj);
        entries += std::int64_t(ni) * nj;
        for (int w = 0; w < wi; ++w)
          offer(rows[std::size_t(from_i[w])], &tile[std::size_t(from_i[w] - i0) * nj], &column_term[std::size_t(j0)],
                &t.ids[std::size_t(j0)], nj);
        float column[kLeafRows];
        for (int w = 0; w < wj; ++w) {
          for (int r = 0; r < ni; ++r) column[r] = tile[std::size_t(r) * nj + std::size_t(from_j[w] - j0)];
          offer(rows[std::size_t(from_j[w])], column, &column_term[std::size_t(i0)], &t.ids[std::size_t(i0)], ni);
        }
        return;
      }
      for (const auto& [from, count, other0, others] :
           {std::tuple{from_i, wi, j0, nj}, std::tuple{from_j, wj, i0, ni}}) {
        if (count == 0) continue;
        for (int w = 0; w < count; ++w)
          std::copy_n(&t.points[std::size_t(from[w]) * dim], dim, &gathered[std::size_t(w) * dim]);
        // tile[count, others] = g_wanted g_other^T
        cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, count, others, dim, 1.f, gathered.data(), dim,
                    &t.points[std::size_t(other0) * dim], dim, 0.f, tile.data(), others);
        entries += std::int64_t(count) * others;
        for (int w = 0; w < count; ++w)
          offer(rows[std::size_t(from[w])], &tile[std::size_t(w) * others], &column_term[std::size_t(other0)],
                &t.ids[std::size_t(other0)], others);
      }
    });
  }
  for (int r = 0; r < n; ++r)
    for (int s = 0; s < k; ++s) out[std::size_t(t.ids[std::size_t(r)]) * k + s] = rows[std::size_t(r)].index(s);
  if (stats) stats->gram_entries += entries;
}

}  // namespace glidr::model
