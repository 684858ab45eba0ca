#include "metrics/point_metrics.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/error.hpp"

namespace glidr::metrics {
namespace {

// The sums over points are deterministic reductions: the same split and order of additions
// whatever the thread schedule, so that the same inputs give the same bits.

/// sum_{x in from} min_{y in to} |x - y|^2, brute force.
double directed_chamfer(const Points3f& from, const Points3f& to) {
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, from.size(), 64), 0.0,
      [&](const tbb::blocked_range<std::size_t>& rows, double sum) {
        for (std::size_t i = rows.begin(); i != rows.end(); ++i) {
          const Eigen::Vector3f x = from[i];
          float best = std::numeric_limits<float>::infinity();
          for (const auto& y : to) best = std::min(best, (x - y).squaredNorm());
          sum += best;
        }
        return sum;
      },
      std::plus<double>());
}

/// The exponents beyond which exp(-e) cannot change `row`: std::exp(-e) is exactly 0 past 746, and
/// past (54 - ilogb(row)) ln 2 it is below 2^(ilogb(row) - 54), under half an ulp of row, so that
/// row + exp(-e) rounds back to row. Skipping those terms leaves every row's sum bit for bit what
/// the plain loop gives, and skips most of a scan's pairs (those more than about 8 m apart at
/// sigma 1 m), whose exp was three quarters of a dense evaluation's time.
double exp_limit(double row) {
  constexpr double kUnderflow = 746.0, kLn2 = 0.6931471805599453;
  return row > 0 ? std::min(kUnderflow, double(54 - std::ilogb(row)) * kLn2) : kUnderflow;
}

/// mean_{x in a, y in b} exp(-|x - y|^2 * gamma).
double mean_kernel(const Points3f& a, const Points3f& b, double gamma) {
  const double sum = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, a.size(), 32), 0.0,
      [&](const tbb::blocked_range<std::size_t>& rows, double partial) {
        for (std::size_t i = rows.begin(); i != rows.end(); ++i) {
          const Eigen::Vector3f x = a[i];
          double row = 0, limit = exp_limit(row);
          for (const auto& y : b) {
            const double e = double((x - y).squaredNorm()) * gamma;
            if (e > limit) continue;
            row += std::exp(-e);
            limit = exp_limit(row);
          }
          partial += row;
        }
        return partial;
      },
      std::plus<double>());
  return sum / (double(a.size()) * double(b.size()));
}

struct CellHash {
  std::size_t operator()(const Eigen::Vector3i& c) const {
    return std::size_t(c.x()) * 73856093u ^ std::size_t(c.y()) * 19349663u ^ std::size_t(c.z()) * 83492791u;
  }
};

}  // namespace

double chamfer(const Points3f& a, const Points3f& b) {
  if (a.empty() && b.empty()) return 0;
  if (a.empty() || b.empty()) return std::numeric_limits<double>::infinity();
  return directed_chamfer(a, b) + directed_chamfer(b, a);
}

double rmse(const Points3f& a, const Points3f& b) {
  if (a.size() != b.size())
    throw Error("rmse: " + std::to_string(a.size()) + " and " + std::to_string(b.size()) + " points do not correspond");
  if (a.empty()) return 0;
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += double((a[i] - b[i]).squaredNorm());
  return std::sqrt(sum / double(a.size()));
}

double mmd_gaussian(const Points3f& a, const Points3f& b, double sigma) {
  if (a.empty() || b.empty()) return a.size() == b.size() ? 0 : std::numeric_limits<double>::infinity();
  const double gamma = 1.0 / (2 * sigma * sigma);
  const double squared = mean_kernel(a, a, gamma) + mean_kernel(b, b, gamma) - 2 * mean_kernel(a, b, gamma);
  return std::sqrt(std::max(0.0, squared));
}

double jsd_voxel(const Points3f& a, const Points3f& b, double cell) {
  if (a.empty() || b.empty()) return a.size() == b.size() ? 0 : std::log(2.0);
  // Per occupied cell: the probability mass of each set.
  std::unordered_map<Eigen::Vector3i, Eigen::Vector2d, CellHash> mass;
  auto add = [&](const Points3f& points, int which) {
    const double w = 1.0 / double(points.size());
    for (const auto& p : points) {
      const Eigen::Vector3i c((p / float(cell)).array().floor().cast<int>());
      auto it = mass.try_emplace(c, Eigen::Vector2d::Zero()).first;
      it->second[which] += w;
    }
  };
  add(a, 0);
  add(b, 1);
  double kl_p = 0, kl_q = 0;
  for (const auto& [c, pq] : mass) {
    const double m = 0.5 * (pq[0] + pq[1]);
    if (pq[0] > 0) kl_p += pq[0] * std::log(pq[0] / m);
    if (pq[1] > 0) kl_q += pq[1] * std::log(pq[1] / m);
  }
  return 0.5 * (kl_p + kl_q);
}

}  // namespace glidr::metrics
