#include "model/edge_ops.hpp"

#include <ATen/Parallel.h>

#include <algorithm>
#include <limits>

namespace glidr::model {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

/// For each node i, the k smallest entries of row i of `score` [N, N] (ties: lower index first).
void select_k_smallest(const float* score, int n, int k, std::int64_t* out) {
  at::parallel_for(0, n, 16, [&](std::int64_t begin, std::int64_t end) {
    std::vector<std::pair<float, int>> best(static_cast<std::size_t>(k));
    for (std::int64_t i = begin; i < end; ++i) {
      const float* row = score + i * n;
      int filled = 0;
      for (int j = 0; j < n; ++j) {
        const float s = row[j];
        if (filled == k && !(s < best[std::size_t(k - 1)].first)) continue;
        int at = filled < k ? filled++ : k - 1;  // insertion into the sorted list
        while (at > 0 && s < best[std::size_t(at - 1)].first) {
          best[std::size_t(at)] = best[std::size_t(at - 1)];
          --at;
        }
        best[std::size_t(at)] = {s, j};
      }
      for (int t = 0; t < k; ++t) out[i * k + t] = best[std::size_t(std::min(t, filled - 1))].second;
    }
  });
}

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
    at::parallel_for(0, B * N, 64, [&](std::int64_t begin, std::int64_t end) {
      for (std::int64_t bi = begin; bi < end; ++bi) {
        const std::int64_t b = bi / N;
        float* mx = maxp + bi * C;
        float* mn = minp + bi * C;
        std::int32_t* amx = amaxp + bi * C;
        std::int32_t* amn = aminp + bi * C;
        for (std::int64_t t = 0; t < K; ++t) {
          const std::int32_t j = std::int32_t(ip[bi * K + t]);
          const float* row = vp + (b * N + j) * C;
          if (t == 0) {
            std::copy(row, row + C, mx);
            std::copy(row, row + C, mn);
            std::fill(amx, amx + C, j);
            std::fill(amn, amn + C, j);
            continue;
          }
          for (std::int64_t c = 0; c < C; ++c) {
            if (row[c] > mx[c]) mx[c] = row[c], amx[c] = j;
            if (row[c] < mn[c]) mn[c] = row[c], amn[c] = j;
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
    const auto arg_max = saved[0], arg_min = saved[1];
    const std::int64_t B = arg_max.size(0), C = arg_max.size(2);
    auto grad = torch::zeros({B, N, C}, torch::kFloat32);
    float* gp = grad.data_ptr<float>();
    // Deterministic and race-free: each thread owns a range of (batch, channel) columns.
    for (int which = 0; which < 2; ++which) {
      if (!grads[std::size_t(which)].defined()) continue;
      const auto g = grads[std::size_t(which)].contiguous();
      const float* g_in = g.data_ptr<float>();
      const std::int32_t* arg = (which == 0 ? arg_max : arg_min).data_ptr<std::int32_t>();
      at::parallel_for(0, B * C, 16, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t bc = begin; bc < end; ++bc) {
          const std::int64_t b = bc / C, c = bc % C;
          for (std::int64_t i = 0; i < N; ++i) {
            const std::int64_t at = (b * N + i) * C + c;
            gp[(b * N + arg[at]) * C + c] += g_in[at];
          }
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
    at::parallel_for(0, B * N, 64, [&](std::int64_t begin, std::int64_t end) {
      for (std::int64_t bi = begin; bi < end; ++bi) {
        const std::int64_t b = bi / N;
        float* o = op + bi * C;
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
    at::parallel_for(0, B, 1, [&](std::int64_t begin, std::int64_t end) {
      for (std::int64_t b = begin; b < end; ++b)
        for (std::int64_t i = 0; i < N; ++i)
          for (std::int64_t t = 0; t < K; ++t) {
            float* dst = out + (b * N + ip[(b * N + i) * K + t]) * C;
            const float* src = gp + (b * N + i) * C;
            for (std::int64_t c = 0; c < C; ++c) dst[c] += src[c];
          }
    });
    return {grad, torch::Tensor()};
  }
};

}  // namespace

torch::Tensor knn_indices(const torch::Tensor& features, const torch::Tensor& valid, int k) {
  torch::NoGradGuard no_grad;
  const auto f = features.contiguous().to(torch::kFloat32);
  const std::int64_t B = f.size(0), N = f.size(1);
  k = int(std::min<std::int64_t>(k, N));
  auto index = torch::empty({B, N, k}, torch::kInt64);
  // score(i, j) = |f_j|^2 - 2 f_i . f_j ranks j by distance from i (|f_i|^2 is constant per row);
  // invalid nodes are pushed behind every valid one.
  const auto penalty = (~valid.to(torch::kBool)).to(torch::kFloat32) * 1e30f;  // [B, N]
  for (std::int64_t b = 0; b < B; ++b) {
    const auto fb = f[b];
    auto score = torch::addmm((fb * fb).sum(1).unsqueeze(0) + penalty[b].unsqueeze(0), fb, fb.t(), 1.0, -2.0).contiguous();
    select_k_smallest(score.data_ptr<float>(), int(N), k, index[b].data_ptr<std::int64_t>());
  }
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
