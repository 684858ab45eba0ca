#include "train/clutter.hpp"

#include <cmath>
#include <random>
#include <vector>

#include "core/error.hpp"

namespace glidr::train {
namespace {

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

struct Structure {
  int first_column = 0, columns = 1;
  double distance = 0, bottom = 0, top = 0;  // metres: horizontal distance; z range, sensor frame
  double hit_probability = 1, depth = 0;     // a bush's porosity and thickness
  bool pole = true;
};

Structure draw(std::mt19937_64& rng, int width, double poles) {
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  Structure s;
  s.pole = std::bernoulli_distribution(poles)(rng);
  s.first_column = std::uniform_int_distribution<int>(0, width - 1)(rng);
  if (s.pole) {
    s.distance = uniform(2.5, 30);
    s.bottom = -10;  // below the ground: the ground in front hides its foot
    s.top = uniform(0, 3.5);
  } else {
    s.columns = std::uniform_int_distribution<int>(1, 4)(rng);
    s.distance = uniform(2.5, 20);
    s.bottom = uniform(-1.8, 0.5);
    s.top = s.bottom + uniform(0.6, 3);
    s.hit_probability = uniform(0.4, 0.9);
    s.depth = uniform(0, 0.8);
  }
  return s;
}

}  // namespace

std::int64_t add_static_clutter(torch::Tensor& input, torch::Tensor& target, const torch::Tensor& input_valid,
                                const torch::Tensor& target_valid, const torch::Tensor& frames, int epoch, float scale,
                                int height, int width, const ClutterOptions& options) {
  if (options.per_frame <= 0) return 0;
  const std::int64_t n = std::int64_t(height) * width;
  const std::int64_t batch = input.dim() == 3 ? input.size(0) : -1;
  const std::vector<std::int64_t> nodes{batch, n};
  if (input.dim() != 3 || input.sizes() != target.sizes() || input.size(1) != n || input.size(2) != 3 ||
      frames.numel() != batch || input_valid.sizes() != nodes || target_valid.sizes() != nodes ||
      input.scalar_type() != torch::kFloat || target.scalar_type() != torch::kFloat || !input.is_contiguous() ||
      !target.is_contiguous()) {
    throw Error("static clutter: expected contiguous float [B, " + std::to_string(n) + ", 3] input and target, [B, " +
                std::to_string(n) + "] masks and B frame indices");
  }
  const auto in_valid = input_valid.to(torch::kBool).contiguous(),
             out_valid = target_valid.to(torch::kBool).contiguous();
  const auto index = frames.to(torch::kInt64).contiguous();
  const auto* frame = index.data_ptr<std::int64_t>();
  std::int64_t changed = 0;
  for (std::int64_t b = 0; b < batch; ++b) {
    std::mt19937_64 rng(splitmix(splitmix(splitmix(options.seed) ^ std::uint64_t(epoch)) ^ std::uint64_t(frame[b])));
    float* x_in = input.data_ptr<float>() + b * n * 3;
    float* x_out = target.data_ptr<float>() + b * n * 3;
    const bool* v_in = in_valid.data_ptr<bool>() + b * n;
    const bool* v_out = out_valid.data_ptr<bool>() + b * n;
    const int count = std::poisson_distribution<int>(options.per_frame)(rng);
    for (int k = 0; k < count; ++k) {
      const Structure s = draw(rng, width, options.poles);
      const double jitter_sd = s.pole ? 0.03 : 0.0;
      for (int c = 0; c < s.columns; ++c) {
        const int column = (s.first_column + c) % width;
        for (int row = 0; row < height; ++row) {
          const std::int64_t p = std::int64_t(row) * width + column;
          // Drawn for every pixel of the structure, taken or not, so that one pixel's fate does
          // not shift the next one's draws.
          const bool hit = std::bernoulli_distribution(s.hit_probability)(rng);
          const double behind = s.depth * std::uniform_real_distribution<double>(0, 1)(rng);
          const double jitter = jitter_sd * std::normal_distribution<double>(0, 1)(rng);
          if (!hit || !v_in[p] || !v_out[p]) continue;
          float* a = x_in + 3 * p;
          float* t = x_out + 3 * p;
          const double r_in = scale * std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]);
          const double r_out = scale * std::sqrt(double(t[0]) * t[0] + double(t[1]) * t[1] + double(t[2]) * t[2]);
          if (!(r_out > 0) || std::abs(r_in - r_out) > kSameSurface) continue;  // not a static pixel
          const double ux = scale * t[0] / r_out, uy = scale * t[1] / r_out, uz = scale * t[2] / r_out;
          const double horizontal = std::sqrt(ux * ux + uy * uy);
          if (horizontal < 1e-6) continue;
          const double range = s.distance / horizontal;  // the ray's hit on the structure's front
          const double z = range * uz;
          if (z < s.bottom || z > s.top) continue;
          const double r = range + behind + jitter;
          if (!(r > 0) || r > std::min(r_in, r_out) - kClutterMargin) continue;
          for (int d = 0; d < 3; ++d) a[d] = t[d] = float(r * (d == 0 ? ux : d == 1 ? uy : uz) / scale);
          ++changed;
        }
      }
    }
  }
  return changed;
}

}  // namespace glidr::train
