#include "model/edge_ops.hpp"

#include <cblas.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "model/spatial_knn.hpp"
#include "model/top_k.hpp"

namespace glidr::model {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

constexpr int kTileRows = 128;  // rows and columns of a Gram tile

/// Offers `count` (<= kTileRows) columns j0.. to a row: score(j) = column_term[j] - 2 gram[j],
/// which ranks j by squared distance (|f_i|^2 is the same for the whole row).
void offer(TopK& row, const float* gram, const float* column_term, std::int32_t j0, int count) {
  float score[kTileRows];
  for (int t = 0; t < count; ++t) score[t] = column_term[t] - 2.f * gram[t];
  constexpr int kChunk = 16;
  for (int c0 = 0; c0 < count; c0 += kChunk) {
    const int c1 = std::min(count, c0 + kChunk);
    // Most chunks hold nothing within the k-th score so far: a vectorised count skips them.
    const float bound = row.bound();
    int within = 0;
    for (int t = c0; t < c1; ++t) within += score[t] <= bound;
    if (within == 0) continue;
    for (int t = c0; t < c1; ++t) row.offer(score[t], j0 + t);
  }
}

/// One pass over an off-diagonal tile [ni, nj] = f_I f_J^T: which of its rows (nodes of I) and
/// which of its columns (nodes of J) hold a score within that node's bound (its k-th score so far,
/// +inf while its list is not full). Only those are offered: bounds only shrink, so nothing that
/// could enter a list is passed over, and the rest of the tile costs one compare per side.
void screen_tile(const float* tile, int ni, int nj, const float* terms_i, const float* terms_j, const float* bound_i,
                 const float* bound_j, std::int32_t* row_hit, std::int32_t* column_hit) {
  std::fill_n(column_hit, nj, 0);
  for (int r = 0; r < ni; ++r) {
    const float* __restrict gram = tile + r * nj;
    const float bound = bound_i[r], term = terms_i[r];
    std::int32_t any = 0;
    for (int c = 0; c < nj; ++c) {  // this vectorises
      const float twice = 2.f * gram[c];
      any |= std::int32_t(terms_j[c] - twice <= bound);
      column_hit[c] |= std::int32_t(term - twice <= bound_j[c]);
    }
    row_hit[r] = any;
  }
}

/// The pairs of blocks (I <= J) of a symmetric tiling, in rounds whose pairs share no block, so
/// that one round's tiles update disjoint rows in parallel: the circle method's n - 1 rounds of
/// n / 2 pairs (n made even with a dummy block), after a first round of the diagonal tiles: nodes
/// near in index are mostly near in space, so each row starts with a tight k-th distance and the
/// later tiles' chunks are mostly skipped.
std::vector<std::vector<std::pair<int, int>>> tile_rounds(int blocks) {
  const int n = blocks + blocks % 2;
  std::vector<std::vector<std::pair<int, int>>> rounds(1);
  for (int i = 0; i < blocks; ++i) rounds[0].push_back({i, i});
  for (int r = 0; r < n - 1; ++r) {
    std::vector<std::pair<int, int>> round;
    for (int i = 0; i < n / 2; ++i) {
      const int a = i == 0 ? n - 1 : (r + i) % (n - 1), b = i == 0 ? r : (r - i + n - 1) % (n - 1);
      if (a < blocks && b < blocks) round.push_back({std::min(a, b), std::max(a, b)});
    }
    rounds.push_back(round);
  }
  return rounds;
}

/// Forward: max / min reductions that also keep the arg max / arg min (first attained), written
/// so that they vectorise. Backward: each batch scatters its gradients to the arg extremes (batches
/// own disjoint rows, so in parallel it is race-free and deterministic).
class ExtremaFunction : public torch::autograd::Function<ExtremaFunction> {
 public:
  static tensor_list forward(AutogradContext* ctx, const torch::Tensor& values, const torch::Tensor& index) {
    const auto v = values.contiguous();
    const auto idx = index.contiguous();
    const std::int64_t B = v.size(0), N = v.size(1), C = v.size(2), K = idx.size(2);
    auto max = torch::empty_like(v), min = torch::empty_like(v);
    auto arg_max = torch::empty({B, N, C}, torch::kInt32), arg_min = torch::empty({B, N, C}, torch::kInt32);
    const float* vp = v.data_ptr<float>();
    const std::int64_t* ip = idx.data_ptr<std::int64_t>();
    float *maxp = max.data_ptr<float>(), *minp = min.data_ptr<float>();
    std::int32_t *amaxp = arg_max.data_ptr<std::int32_t>(), *aminp = arg_min.data_ptr<std::int32_t>();
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, B * N, 32), [&](const tbb::blocked_range<std::int64_t>& nodes) {
      for (std::int64_t bi = nodes.begin(); bi < nodes.end(); ++bi) {
        const std::int64_t base = (bi / N) * N;
        float* __restrict mx = maxp + bi * C;
        float* __restrict mn = minp + bi * C;
        std::int32_t* __restrict amx = amaxp + bi * C;
        std::int32_t* __restrict amn = aminp + bi * C;
        const std::int32_t first = std::int32_t(ip[bi * K]);
        std::copy_n(vp + (base + first) * C, C, mx);
        std::copy_n(vp + (base + first) * C, C, mn);
        std::fill_n(amx, C, first);
        std::fill_n(amn, C, first);
        for (std::int64_t t = 1; t < K; ++t) {
          const std::int32_t j = std::int32_t(ip[bi * K + t]);
          const float* __restrict row = vp + (base + j) * C;
          for (std::int64_t c = 0; c < C; ++c) {  // arithmetic instead of branches: this vectorises
            const float r = row[c];
            const std::int32_t above = r > mx[c], below = r < mn[c];
            amx[c] += above * (j - amx[c]);
            amn[c] += below * (j - amn[c]);
            mx[c] = std::max(mx[c], r);
            mn[c] = std::min(mn[c], r);
          }
        }
      }
    });
    ctx->save_for_backward({arg_max, arg_min});
    ctx->saved_data["nodes"] = N;
    ctx->mark_non_differentiable({arg_max, arg_min});
    return {max, min};
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const std::int64_t N = ctx->saved_data["nodes"].toInt();
    const std::int64_t B = saved[0].size(0), C = saved[0].size(2);
    auto grad = torch::zeros({B, N, C}, torch::kFloat32);
    float* gp = grad.data_ptr<float>();
    for (int which = 0; which < 2; ++which) {
      if (!grads[std::size_t(which)].defined()) continue;
      const auto g = grads[std::size_t(which)].contiguous();
      const float* g_in = g.data_ptr<float>();
      const std::int32_t* arg = saved[std::size_t(which)].data_ptr<std::int32_t>();
      tbb::parallel_for(std::int64_t(0), B, [&](std::int64_t b) {
        float* rows = gp + b * N * C;
        for (std::int64_t i = 0; i < N; ++i) {
          const std::int64_t at = (b * N + i) * C;
          for (std::int64_t c = 0; c < C; ++c) rows[std::int64_t(arg[at + c]) * C + c] += g_in[at + c];
        }
      });
    }
    return {grad, torch::Tensor()};
  }
};

class SumFunction : public torch::autograd::Function<SumFunction> {
 public:
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& values, const torch::Tensor& index) {
    const auto v = values.contiguous();
    const auto idx = index.contiguous();
    const std::int64_t B = v.size(0), N = v.size(1), C = v.size(2), K = idx.size(2);
    auto out = torch::zeros_like(v);
    const float* vp = v.data_ptr<float>();
    const std::int64_t* ip = idx.data_ptr<std::int64_t>();
    float* op = out.data_ptr<float>();
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, B * N, 32), [&](const tbb::blocked_range<std::int64_t>& nodes) {
      for (std::int64_t bi = nodes.begin(); bi < nodes.end(); ++bi) {
        const std::int64_t b = bi / N;
        float* __restrict o = op + bi * C;
        for (std::int64_t t = 0; t < K; ++t) {
          const float* row = vp + (b * N + ip[bi * K + t]) * C;
          for (std::int64_t c = 0; c < C; ++c) o[c] += row[c];
        }
      }
    });
    ctx->save_for_backward({idx});
    return out;
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const auto idx = ctx->get_saved_variables()[0];
    const auto g = grads[0].contiguous();
    const std::int64_t B = g.size(0), N = g.size(1), C = g.size(2), K = idx.size(2);
    auto grad = torch::zeros_like(g);
    const float* gp = g.data_ptr<float>();
    const std::int64_t* ip = idx.data_ptr<std::int64_t>();
    float* out = grad.data_ptr<float>();
    tbb::parallel_for(std::int64_t(0), B, [&](std::int64_t b) {  // batches own disjoint rows
      for (std::int64_t i = 0; i < N; ++i)
        for (std::int64_t t = 0; t < K; ++t) {
          float* __restrict dst = out + (b * N + ip[(b * N + i) * K + t]) * C;
          const float* __restrict src = gp + (b * N + i) * C;
          for (std::int64_t c = 0; c < C; ++c) dst[c] += src[c];
        }
    });
    return {grad, torch::Tensor()};
  }
};

/// Row ranges of an M-row product: a fixed number of chunks (not the thread count), so that the
/// weight gradient's sum runs in the same order on any machine.
std::vector<std::pair<std::int64_t, std::int64_t>> row_chunks(std::int64_t rows) {
  const std::int64_t chunks = std::max<std::int64_t>(1, std::min<std::int64_t>(8, rows / 256));
  std::vector<std::pair<std::int64_t, std::int64_t>> out;
  for (std::int64_t c = 0; c < chunks; ++c) out.push_back({rows * c / chunks, rows * (c + 1) / chunks});
  return out;
}

class LinearFunction : public torch::autograd::Function<LinearFunction> {
 public:
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& weight) {
    const auto x2 = x.reshape({-1, x.size(-1)}).contiguous();
    const auto w = weight.contiguous();
    auto out = torch::empty({x2.size(0), w.size(0)}, x2.options());
    // Each scan's rows in the chunks of a scan alone: a node's output does not depend on the
    // other scans of its batch, to the bit (a rank's part of a batch computes what the whole does).
    const std::int64_t scans = x.dim() == 3 ? x.size(0) : 1, per_scan = scans > 0 ? x2.size(0) / scans : 0;
    std::vector<std::pair<std::int64_t, std::int64_t>> chunks;
    for (std::int64_t b = 0; b < scans; ++b)
      for (const auto& [first, last] : row_chunks(per_scan)) chunks.push_back({b * per_scan + first, b * per_scan + last});
    tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
      torch::NoGradGuard no_grad;  // grad mode is per thread: TBB's workers start with it on
      auto rows = out.slice(0, chunks[c].first, chunks[c].second);
      at::mm_out(rows, x2.slice(0, chunks[c].first, chunks[c].second), w.t());
    });
    ctx->save_for_backward({x2, w});
    std::vector<std::int64_t> shape(x.sizes().begin(), x.sizes().end());
    shape.back() = w.size(0);
    return out.view(shape);
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto& x2 = saved[0];
    const auto& w = saved[1];
    const auto g = grads[0].reshape({-1, w.size(0)}).contiguous();
    auto grad_x = torch::empty_like(x2);
    const auto chunks = row_chunks(x2.size(0));
    std::vector<torch::Tensor> partial(chunks.size());
    tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
      torch::NoGradGuard no_grad;
      const auto gc = g.slice(0, chunks[c].first, chunks[c].second);
      auto rows = grad_x.slice(0, chunks[c].first, chunks[c].second);
      at::mm_out(rows, gc, w);
      partial[c] = torch::mm(gc.t(), x2.slice(0, chunks[c].first, chunks[c].second));
    });
    auto grad_w = partial[0];
    for (std::size_t c = 1; c < partial.size(); ++c) grad_w = grad_w + partial[c];
    std::vector<std::int64_t> shape(grads[0].sizes().begin(), grads[0].sizes().end());
    shape.back() = x2.size(1);
    return {grad_x.view(shape), grad_w};
  }
};

}  // namespace

torch::Tensor edge_max_activation(const torch::Tensor& values, const torch::Tensor& node, const torch::Tensor& index,
                                  const torch::Tensor& bias, double negative_slope) {
  const auto v = values.contiguous(), nd = node.contiguous(), idx = index.contiguous();
  const auto bv = bias.to(torch::kFloat32).contiguous();
  const std::int64_t B = v.size(0), N = v.size(1), C = v.size(2), K = idx.size(2);
  auto out = torch::empty_like(v);
  const float *vp = v.data_ptr<float>(), *np = nd.data_ptr<float>(), *bp = bv.data_ptr<float>();
  const std::int64_t* ip = idx.data_ptr<std::int64_t>();
  float* op = out.data_ptr<float>();
  const float slope = float(negative_slope);
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, B * N, 32), [&](const tbb::blocked_range<std::int64_t>& nodes) {
    for (std::int64_t bi = nodes.begin(); bi < nodes.end(); ++bi) {
      const std::int64_t base = (bi / N) * N;
      float* __restrict o = op + bi * C;
      std::copy_n(vp + (base + ip[bi * K]) * C, C, o);
      for (std::int64_t t = 1; t < K; ++t) {
        const float* __restrict row = vp + (base + ip[bi * K + t]) * C;
        for (std::int64_t c = 0; c < C; ++c) o[c] = std::max(o[c], row[c]);
      }
      const float* __restrict n_row = np + bi * C;
      for (std::int64_t c = 0; c < C; ++c) {
        const float y = o[c] + n_row[c] + bp[c];
        o[c] = y >= 0 ? y : slope * y;
      }
    }
  });
  return out;
}

torch::Tensor parallel_linear(const torch::Tensor& x, const torch::Tensor& weight) { return LinearFunction::apply(x, weight); }

torch::Tensor knn_indices(const torch::Tensor& features, const torch::Tensor& valid, int k) {
  torch::NoGradGuard no_grad;
  const auto f = features.to(torch::kFloat32).contiguous();
  const auto ok = valid.to(torch::kBool).contiguous();
  const std::int64_t B = f.size(0), N = f.size(1), C = f.size(2);
  k = int(std::min<std::int64_t>(k, N));
  const float* fp = f.data_ptr<float>();
  const bool* vp = ok.data_ptr<bool>();
  // Squared norms (the Gram route's column terms), which also find any NaN or Inf feature.
  // Invalid nodes get a column term of 1e30, behind every valid node.
  std::vector<float> column_term(std::size_t(B * N));
  bool finite = true;
  for (std::int64_t i = 0; i < B * N; ++i) {
    double norm = 0;
    for (std::int64_t c = 0; c < C; ++c) norm += double(fp[i * C + c]) * fp[i * C + c];
    finite = finite && std::isfinite(norm);
    column_term[std::size_t(i)] = float(norm) + (vp[i] ? 0.f : 1e30f);
  }
  if (!finite) {  // such a node would poison its tiles' scores (inf - inf): invalid, at the origin
    const auto usable = torch::isfinite(f).all(2);
    return knn_indices(torch::where(usable.unsqueeze(2), f, torch::zeros_like(f)), ok & usable, k);
  }
  auto index = torch::empty({B, N, k}, torch::kInt64);
  if (C <= kSpatialKnnMaxDim) {  // the first layer's x, y, z: a k-d tree, no all-pairs selection
    std::vector<std::int32_t> indices(std::size_t(B * N * k));
    for (std::int64_t b = 0; b < B; ++b) spatial_knn(fp + b * N * C, vp + b * N, int(N), int(C), k, &indices[std::size_t(b * N * k)]);
    std::copy(indices.begin(), indices.end(), index.data_ptr<std::int64_t>());
    return index;
  }
  // The Gram matrix f f^T is symmetric: each tile of it above the diagonal is computed once (a
  // single-threaded sgemm, small enough to stay in cache) and offered to the rows of both of its
  // blocks, so the products cost half of the full N x N.
  std::vector<std::uint64_t> keys(std::size_t(B * N * k));
  std::vector<TopK> rows(std::size_t(B * N));
  for (std::int64_t i = 0; i < B * N; ++i) rows[std::size_t(i)] = TopK(&keys[std::size_t(i * k)], k);

  const int blocks = int((N + kTileRows - 1) / kTileRows);
  for (const auto& round : tile_rounds(blocks)) {
    const std::int64_t tasks = B * std::int64_t(round.size());
    tbb::parallel_for(std::int64_t(0), tasks, [&](std::int64_t task) {
      thread_local std::vector<float> tile;
      tile.resize(std::size_t(kTileRows) * kTileRows);
      const std::int64_t b = task / std::int64_t(round.size());
      const auto [I, J] = round[std::size_t(task % std::int64_t(round.size()))];
      const int i0 = I * kTileRows, j0 = J * kTileRows;
      const int ni = int(std::min<std::int64_t>(kTileRows, N - i0)), nj = int(std::min<std::int64_t>(kTileRows, N - j0));
      const float* fb = fp + b * N * C;
      const float* terms = column_term.data() + b * N;
      TopK* row = rows.data() + b * N;
      // tile[ni, nj] = f_I f_J^T
      cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, ni, nj, int(C), 1.f, fb + i0 * C, int(C), fb + j0 * C, int(C), 0.f,
                  tile.data(), nj);
      if (I == J) {
        for (int r = 0; r < ni; ++r) offer(row[i0 + r], tile.data() + r * nj, terms + j0, j0, nj);
        return;
      }
      float bound_i[kTileRows], bound_j[kTileRows], column[kTileRows];
      std::int32_t row_hit[kTileRows], column_hit[kTileRows];
      for (int r = 0; r < ni; ++r) bound_i[r] = row[i0 + r].bound();
      for (int c = 0; c < nj; ++c) bound_j[c] = row[j0 + c].bound();
      screen_tile(tile.data(), ni, nj, terms + i0, terms + j0, bound_i, bound_j, row_hit, column_hit);
      for (int r = 0; r < ni; ++r)
        if (row_hit[r]) offer(row[i0 + r], tile.data() + r * nj, terms + j0, j0, nj);
      for (int c = 0; c < nj; ++c) {
        if (!column_hit[c]) continue;
        for (int r = 0; r < ni; ++r) column[r] = tile[std::size_t(r * nj + c)];
        offer(row[j0 + c], column, terms + i0, i0, ni);
      }
    });
  }
  std::int64_t* out = index.data_ptr<std::int64_t>();
  for (std::int64_t i = 0; i < B * N; ++i)
    for (int t = 0; t < k; ++t) out[i * k + t] = rows[std::size_t(i)].index(t);
  return index;
}

Extrema neighbour_extrema(const torch::Tensor& values, const torch::Tensor& index) {
  auto out = ExtremaFunction::apply(values, index);
  return {out[0], out[1]};
}

torch::Tensor neighbour_sum(const torch::Tensor& values, const torch::Tensor& index) {
  return SumFunction::apply(values, index);
}

}  // namespace glidr::model
