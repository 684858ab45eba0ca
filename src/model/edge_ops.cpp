#include "model/edge_ops.hpp"

#include <cblas.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "model/feature_knn.hpp"
#include "model/spatial_knn.hpp"

namespace glidr::model {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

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
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, B * N, 32),
                      [&](const tbb::blocked_range<std::int64_t>& nodes) {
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
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, B * N, 32),
                      [&](const tbb::blocked_range<std::int64_t>& nodes) {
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
      for (const auto& [first, last] : row_chunks(per_scan))
        chunks.push_back({b * per_scan + first, b * per_scan + last});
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

torch::Tensor parallel_linear(const torch::Tensor& x, const torch::Tensor& weight) {
  return LinearFunction::apply(x, weight);
}

torch::Tensor knn_indices(const torch::Tensor& features, const torch::Tensor& valid, int k) {
  torch::NoGradGuard no_grad;
  const auto f = features.to(torch::kFloat32).contiguous();
  const auto ok = valid.to(torch::kBool).contiguous();
  const std::int64_t B = f.size(0), N = f.size(1), C = f.size(2);
  k = int(std::min<std::int64_t>(k, N));
  const float* fp = f.data_ptr<float>();
  const bool* vp = ok.data_ptr<bool>();
  // A NaN or Inf node would poison the distances (inf - inf): it is made invalid, at the origin.
  bool finite = true;
  for (std::int64_t i = 0; i < B * N * C; ++i) finite = finite && std::isfinite(fp[i]);
  if (!finite) {
    const auto usable = torch::isfinite(f).all(2);
    return knn_indices(torch::where(usable.unsqueeze(2), f, torch::zeros_like(f)), ok & usable, k);
  }
  // The first layer's x, y, z: a k-d tree; wider features: the leaf-tiled Gram route. One scan
  // per task.
  std::vector<std::int32_t> indices(std::size_t(B * N * k));
  tbb::parallel_for(std::int64_t(0), B, [&](std::int64_t b) {
    std::int32_t* rows = &indices[std::size_t(b * N * k)];
    if (C <= kSpatialKnnMaxDim)
      spatial_knn(fp + b * N * C, vp + b * N, int(N), int(C), k, rows);
    else
      feature_knn(fp + b * N * C, vp + b * N, int(N), int(C), k, rows);
  });
  auto index = torch::empty({B, N, k}, torch::kInt64);
  std::copy(indices.begin(), indices.end(), index.data_ptr<std::int64_t>());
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
