#pragma once
// Test oracle: metrics::mmd_gaussian as the plain double loop, every pair's exp added, summed in
// the library's deterministic reduction (rows in blocks of 32, the same split), so that the
// library's skipped terms (those that cannot change a row's sum) must leave its result bit for bit
// this one.
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "metrics/point_metrics.hpp"

namespace glidr::oracles {

inline double naive_mean_kernel(const Points3f& a, const Points3f& b, double gamma) {
  const double sum = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, a.size(), 32), 0.0,
      [&](const tbb::blocked_range<std::size_t>& rows, double partial) {
        for (std::size_t i = rows.begin(); i != rows.end(); ++i) {
          double row = 0;
          for (const auto& y : b) row += std::exp(-double((a[i] - y).squaredNorm()) * gamma);
          partial += row;
        }
        return partial;
      },
      std::plus<double>());
  return sum / (double(a.size()) * double(b.size()));
}

/// Non-empty a and b.
inline double naive_mmd_gaussian(const Points3f& a, const Points3f& b, double sigma) {
  const double gamma = 1.0 / (2 * sigma * sigma);
  const double squared =
      naive_mean_kernel(a, a, gamma) + naive_mean_kernel(b, b, gamma) - 2 * naive_mean_kernel(a, b, gamma);
  return std::sqrt(std::max(0.0, squared));
}

}  // namespace glidr::oracles
