#include "metrics/emd.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numeric>

#include "core/error.hpp"

namespace glidr::metrics {
namespace {

constexpr float kMinusInf = -std::numeric_limits<float>::infinity();

/// A bidder's two best objects by value -|a - b_j| - p_j: the first (the lowest index among equal
/// values) and the second best value over the other objects.
struct Best2 {
  std::size_t index = std::numeric_limits<std::size_t>::max();
  float first = kMinusInf;
  float second = kMinusInf;
  void offer(float value, std::size_t j) {
    if (value > first || (value == first && j < index)) {
      second = first;
      first = value;
      index = j;
    } else if (value > second) {
      second = value;
    }
  }
};

/// -|d| - price, computed the same way for a point and for a box's nearest gap, so that a box's
/// bound is never below the value of a point in it (rounding is monotone).
inline float value_of(float dx, float dy, float dz, float price) {
  return -std::sqrt(dx * dx + dy * dy + dz * dz) - price;
}

/// The objects B in a kd-tree whose nodes carry their boxes and their least price, so that a bid
/// (a bidder's best two values) prunes every node whose bound -|a - box| - least price is below
/// the second best found so far. It returns exactly what a scan of the whole row returns: the same
/// values, the same first index, the same second value; the prices only rise, and a node's least
/// price is kept up to date on each rise.
class PricedTree {
 public:
  explicit PricedTree(const Points3f& b) : order_(b.size()), slot_(b.size()), leaf_of_(b.size()) {
    std::iota(order_.begin(), order_.end(), 0);
    build(b, 0, b.size(), -1);
    x_.resize(b.size()), y_.resize(b.size()), z_.resize(b.size()), price_.assign(b.size(), 0.f);
    for (std::size_t s = 0; s < b.size(); ++s) {
      const auto& p = b[order_[s]];
      x_[s] = p.x(), y_[s] = p.y(), z_[s] = p.z();
      slot_[order_[s]] = s;
    }
  }

  float price(std::size_t j) const { return price_[slot_[j]]; }

  void raise_price(std::size_t j, float delta) {
    price_[slot_[j]] += delta;
    Node& leaf = nodes_[std::size_t(leaf_of_[slot_[j]])];
    leaf.least_price =
        *std::min_element(price_.begin() + std::ptrdiff_t(leaf.begin), price_.begin() + std::ptrdiff_t(leaf.end));
    for (int up = leaf.parent; up >= 0; up = nodes_[std::size_t(up)].parent) {
      Node& node = nodes_[std::size_t(up)];
      const float least =
          std::min(nodes_[std::size_t(node.left)].least_price, nodes_[std::size_t(node.right)].least_price);
      if (least == node.least_price) break;
      node.least_price = least;
    }
  }

  Best2 best_two(const Eigen::Vector3f& a) const {
    Best2 best;
    search(0, a.x(), a.y(), a.z(), best);
    return best;
  }

 private:
  struct Node {
    float lo[3], hi[3];
    float least_price = 0;
    std::size_t begin = 0, end = 0;  // slots
    int left = -1, right = -1, parent = -1;
  };
  static constexpr std::size_t kLeaf = 16;

  int build(const Points3f& b, std::size_t begin, std::size_t end, int parent) {
    const int id = int(nodes_.size());
    nodes_.push_back({});
    Node node;
    node.begin = begin, node.end = end, node.parent = parent;
    Eigen::Vector3f lo = b[order_[begin]], hi = lo;
    for (std::size_t s = begin; s < end; ++s) lo = lo.cwiseMin(b[order_[s]]), hi = hi.cwiseMax(b[order_[s]]);
    for (int d = 0; d < 3; ++d) node.lo[d] = lo[d], node.hi[d] = hi[d];
    if (end - begin > kLeaf) {
      int axis = 0;
      (hi - lo).maxCoeff(&axis);
      const std::size_t mid = begin + (end - begin) / 2;
      std::nth_element(order_.begin() + std::ptrdiff_t(begin), order_.begin() + std::ptrdiff_t(mid),
                       order_.begin() + std::ptrdiff_t(end), [&](std::size_t i, std::size_t j) {
                         return b[i][axis] < b[j][axis] || (b[i][axis] == b[j][axis] && i < j);
                       });
      node.left = build(b, begin, mid, id);
      node.right = build(b, mid, end, id);
    } else {
      for (std::size_t s = begin; s < end; ++s) leaf_of_[s] = id;
    }
    nodes_[std::size_t(id)] = node;
    return id;
  }

  float bound(const Node& node, float ax, float ay, float az) const {
    const float gx = std::max({node.lo[0] - ax, 0.f, ax - node.hi[0]});
    const float gy = std::max({node.lo[1] - ay, 0.f, ay - node.hi[1]});
    const float gz = std::max({node.lo[2] - az, 0.f, az - node.hi[2]});
    return value_of(gx, gy, gz, node.least_price);
  }

  void search(int id, float ax, float ay, float az, Best2& best) const {
    const Node& node = nodes_[std::size_t(id)];
    if (node.left < 0) {
      for (std::size_t s = node.begin; s < node.end; ++s)
        best.offer(value_of(ax - x_[s], ay - y_[s], az - z_[s], price_[s]), order_[s]);
      return;
    }
    const Node &left = nodes_[std::size_t(node.left)], &right = nodes_[std::size_t(node.right)];
    float near_bound = bound(left, ax, ay, az), far_bound = bound(right, ax, ay, az);
    int near = node.left, far = node.right;
    if (far_bound > near_bound) std::swap(near, far), std::swap(near_bound, far_bound);
    if (near_bound >= best.second) search(near, ax, ay, az, best);
    if (far_bound >= best.second) search(far, ax, ay, az, best);
  }

  std::vector<Node> nodes_;
  std::vector<std::size_t> order_;        // slot -> object
  std::vector<std::size_t> slot_;         // object -> slot
  std::vector<int> leaf_of_;              // slot -> leaf node
  std::vector<float> x_, y_, z_, price_;  // by slot
};

}  // namespace

EmdResult emd(const Points3f& a, const Points3f& b, const EmdOptions& options) {
  if (a.size() != b.size()) {
    throw Error("emd: sets of " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                " points (EMD needs equal sizes)");
  }
  for (const Points3f* set : {&a, &b}) {
    if (!std::all_of(set->begin(), set->end(), [](const Eigen::Vector3f& p) { return p.allFinite(); })) {
      throw Error("emd: a point with a NaN or infinite coordinate");
    }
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
  PricedTree objects(b);
  Eigen::Vector3f lo = b[0], hi = b[0];
  for (const auto& p : a) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (const auto& p : b) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double max_cost = std::max(double((hi - lo).norm()), 1e-30);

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
      const Best2 best = objects.best_two(a[std::size_t(i)]);
      // Raise the price of the best object so that i is indifferent to the second best, plus eps.
      objects.raise_price(best.index, (best.first - best.second) + float(epsilon));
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
      dual += double(objects.best_two(a[i]).first);
    }
    for (std::size_t j = 0; j < n; ++j) dual += double(objects.price(j));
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
