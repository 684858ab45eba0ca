#include "metrics/emd.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "core/error.hpp"

namespace glidr::metrics {
namespace {

/// B in structure-of-arrays form, so that a bidder's row of costs vectorises.
struct SoaPoints {
  std::vector<float> x, y, z;
  explicit SoaPoints(const Points3f& p) : x(p.size()), y(p.size()), z(p.size()) {
    for (std::size_t j = 0; j < p.size(); ++j) {
      x[j] = p[j].x();
      y[j] = p[j].y();
      z[j] = p[j].z();
    }
  }
};

/// value[j] = -|a - b_j| - price[j] for every object j.
void row_values(const Eigen::Vector3f& a, const SoaPoints& b, const float* price, float* value, std::size_t n) {
  const float ax = a.x(), ay = a.y(), az = a.z();
  for (std::size_t j = 0; j < n; ++j) {
    const float dx = ax - b.x[j], dy = ay - b.y[j], dz = az - b.z[j];
    value[j] = -std::sqrt(dx * dx + dy * dy + dz * dz) - price[j];
  }
}

struct Best2 {
  std::size_t index = 0;
  float first = -std::numeric_limits<float>::infinity();
  float second = -std::numeric_limits<float>::infinity();
};

Best2 best_two(const float* value, std::size_t n) {
  Best2 r;
  for (std::size_t j = 0; j < n; ++j) r.first = std::max(r.first, value[j]);
  r.index = std::size_t(std::find(value, value + n, r.first) - value);
  for (std::size_t j = 0; j < n; ++j) {
    if (j != r.index) r.second = std::max(r.second, value[j]);
  }
  return r;
}

}  // namespace

EmdResult emd(const Points3f& a, const Points3f& b, const EmdOptions& options) {
  if (a.size() != b.size()) {
    throw Error("emd: sets of " + std::to_string(a.size()) + " and " + std::to_string(b.size()) + " points (EMD needs equal sizes)");
  }
  const std::size_t n = a.size();
  EmdResult result;
  result.assignment.assign(n, -1);
  if (n == 0) return result;
  if (n == 1) {
    result.assignment[0] = 0;
    result.cost = result.lower_bound = double((a[0] - b[0]).norm());
    return result;
  }
  const SoaPoints bs(b);
  Eigen::Vector3f lo = b[0], hi = b[0];
  for (const auto& p : a) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (const auto& p : b) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double max_cost = std::max(double((hi - lo).norm()), 1e-30);

  std::vector<float> price(n, 0.f), value(n);
  std::vector<std::int32_t> owner(n);
  double epsilon = max_cost / 4;
  while (true) {
    ++result.phases;
    // One phase: every bidder is unassigned; prices carry over from the last phase.
    std::fill(owner.begin(), owner.end(), -1);
    std::fill(result.assignment.begin(), result.assignment.end(), -1);
    std::deque<std::int32_t> unassigned(n);
    for (std::size_t i = 0; i < n; ++i) unassigned[i] = std::int32_t(i);
    while (!unassigned.empty()) {
      const std::int32_t i = unassigned.front();
      unassigned.pop_front();
      row_values(a[std::size_t(i)], bs, price.data(), value.data(), n);
      const Best2 best = best_two(value.data(), n);
      // Raise the price of the best object so that i is indifferent to the second best, plus eps.
      price[best.index] += (best.first - best.second) + float(epsilon);
      if (owner[best.index] >= 0) {
        result.assignment[std::size_t(owner[best.index])] = -1;
        unassigned.push_back(owner[best.index]);
      }
      owner[best.index] = i;
      result.assignment[std::size_t(i)] = std::int32_t(best.index);
      ++result.bids;
    }
    // Primal cost (in double, from the points) and the dual bound at the current prices.
    double cost = 0, dual = 0;
    for (std::size_t i = 0; i < n; ++i) {
      cost += double((a[i] - b[std::size_t(result.assignment[i])]).norm());
      row_values(a[i], bs, price.data(), value.data(), n);
      dual += double(*std::max_element(value.begin(), value.end()));
    }
    for (float p : price) dual += double(p);
    result.cost = cost;
    result.lower_bound = std::max(0.0, -dual);
    const double gap = cost - result.lower_bound;
    // The float prices limit how small epsilon can usefully get; below that the bound is final.
    const bool precision_floor = epsilon < 1e-7 * max_cost;
    if (gap <= options.relative_gap * cost || gap <= options.absolute_gap || precision_floor) break;
    epsilon /= options.scaling;
  }
  return result;
}

}  // namespace glidr::metrics
