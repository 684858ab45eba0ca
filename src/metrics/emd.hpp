#pragma once
// The Earth Mover's Distance of the paper's supplementary: for equal-size sets A and B,
//   EMD(A, B) = min over bijections phi: A -> B of sum_{x in A} |x - phi(x)|_2,
// solved by Bertsekas' forward auction with epsilon scaling on the costs |a_i - b_j| (computed on
// the fly, so memory stays O(n)).
//
// Accuracy is certified, not assumed: after each scaling phase we evaluate the dual of the
// assignment problem at the auction's prices, pi_i = max_j (-c_ij - p_j), which gives the lower
// bound LB = -(sum_i pi_i + sum_j p_j) <= optimum (weak duality). We stop once
// cost - LB <= relative_gap * cost (or <= absolute_gap), so the returned cost is within
// relative_gap of the optimum: by default 1e-4. (Epsilon-complementary slackness alone would give
// cost <= optimum + n * epsilon; the dual bound is tighter and is checked directly.)
#include <cstdint>
#include <vector>

#include "metrics/point_metrics.hpp"

namespace glidr::metrics {

struct EmdOptions {
  double relative_gap = 1e-4;  // certified bound on (cost - optimum) / cost
  double absolute_gap = 1e-9;  // for (near-)identical sets, in the points' units
  double scaling = 5.0;        // epsilon is divided by this each phase
};

struct EmdResult {
  double cost = 0;                       // sum of |a_i - b_assignment[i]|
  double lower_bound = 0;                // dual bound: lower_bound <= optimum <= cost
  std::vector<std::int32_t> assignment;  // a_i -> b_assignment[i], a permutation
  int phases = 0;
  std::int64_t bids = 0;
};

/// EMD of two sets of equal size; throws Error when the sizes differ.
EmdResult emd(const Points3f& a, const Points3f& b, const EmdOptions& options = {});

}  // namespace glidr::metrics
