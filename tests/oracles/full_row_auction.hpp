#pragma once
// Test oracle: the forward auction with epsilon scaling of metrics/emd.hpp, each bid a scan of the
// bidder's whole row of values -|a - b_j| - p_j (O(n) a bid, the plain algorithm). The library's
// kd-tree bids must give exactly its results: the same bids, prices, assignment and cost.
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <vector>

#include "metrics/emd.hpp"

namespace glidr::oracles {

inline metrics::EmdResult full_row_auction(const Points3f& a, const Points3f& b,
                                           const metrics::EmdOptions& options = {}) {
  const std::size_t n = a.size();
  metrics::EmdResult result;
  result.assignment.assign(n, -1);
  Eigen::Vector3f lo = b[0], hi = b[0];
  for (const auto& p : a) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (const auto& p : b) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double max_cost = std::max(double((hi - lo).norm()), 1e-30);
  std::vector<float> price(n, 0.f), value(n);
  auto row = [&](const Eigen::Vector3f& p) {
    for (std::size_t j = 0; j < n; ++j) {
      const float dx = p.x() - b[j].x(), dy = p.y() - b[j].y(), dz = p.z() - b[j].z();
      value[j] = -std::sqrt(dx * dx + dy * dy + dz * dz) - price[j];
    }
  };
  std::vector<std::int32_t> owner(n);
  double epsilon = max_cost / 4;
  while (true) {
    ++result.phases;
    std::fill(owner.begin(), owner.end(), -1);
    std::fill(result.assignment.begin(), result.assignment.end(), -1);
    std::deque<std::int32_t> unassigned;
    for (std::size_t i = 0; i < n; ++i) unassigned.push_back(std::int32_t(i));
    while (!unassigned.empty()) {
      const std::int32_t i = unassigned.front();
      unassigned.pop_front();
      row(a[std::size_t(i)]);
      const std::size_t best =
          std::size_t(std::max_element(value.begin(), value.end()) - value.begin());  // the first of the best
      float second = -std::numeric_limits<float>::infinity();
      for (std::size_t j = 0; j < n; ++j) {
        if (j != best) second = std::max(second, value[j]);
      }
      price[best] += (value[best] - second) + float(epsilon);
      if (owner[best] >= 0) {
        result.assignment[std::size_t(owner[best])] = -1;
        unassigned.push_back(owner[best]);
      }
      owner[best] = i;
      result.assignment[std::size_t(i)] = std::int32_t(best);
      ++result.bids;
    }
    double cost = 0, dual = 0;
    for (std::size_t i = 0; i < n; ++i) {
      cost += double((a[i] - b[std::size_t(result.assignment[i])]).norm());
      row(a[i]);
      dual += double(*std::max_element(value.begin(), value.end()));
    }
    for (float p : price) dual += double(p);
    result.cost = cost;
    result.lower_bound = std::max(0.0, -dual);
    const double gap = cost - result.lower_bound;
    if (gap <= options.relative_gap * cost || gap <= options.absolute_gap || epsilon < 1e-7 * max_cost) break;
    epsilon /= options.scaling;
  }
  return result;
}

}  // namespace glidr::oracles
