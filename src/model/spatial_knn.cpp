#include "model/spatial_knn.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>
#include <vector>

#include "model/top_k.hpp"

namespace glidr::model {
namespace {

constexpr int kLeafSize = 16;

/// A k-d tree over the valid points, stored in tree order: node ranges are contiguous in
/// `coords` [count, dim] and `ids` (the original indices).
struct KdTree {
  struct Node {
    int begin = 0, end = 0;  // range of tree-ordered points
    int axis = -1;           // -1: a leaf
    float split = 0.f;       // left holds coordinate <= split, right >= split
    int left = -1, right = -1;
  };
  int dim = 0;
  std::vector<float> coords;
  std::vector<std::int32_t> ids;
  std::vector<Node> nodes;  // nodes[0] is the root
};

/// Splits [begin, end) at its median along the axis of the widest spread.
int build(KdTree& tree, const float* points, std::vector<std::int32_t>& order, int begin, int end) {
  const int id = int(tree.nodes.size());
  tree.nodes.push_back({begin, end});
  if (end - begin <= kLeafSize) return id;
  int axis = 0;
  float widest = -1.f;
  for (int c = 0; c < tree.dim; ++c) {
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (int t = begin; t < end; ++t) {
      const float v = points[std::size_t(order[std::size_t(t)]) * std::size_t(tree.dim) + std::size_t(c)];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (hi - lo > widest) widest = hi - lo, axis = c;
  }
  const int mid = begin + (end - begin) / 2;
  const auto coordinate = [&](std::int32_t i) {
    return points[std::size_t(i) * std::size_t(tree.dim) + std::size_t(axis)];
  };
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                   [&](std::int32_t a, std::int32_t b) { return coordinate(a) < coordinate(b); });
  const float split = coordinate(order[std::size_t(mid)]);
  const int left = build(tree, points, order, begin, mid);
  const int right = build(tree, points, order, mid, end);
  tree.nodes[std::size_t(id)].axis = axis;
  tree.nodes[std::size_t(id)].split = split;
  tree.nodes[std::size_t(id)].left = left;
  tree.nodes[std::size_t(id)].right = right;
  return id;
}

KdTree make_tree(const float* points, const bool* valid, int n, int dim) {
  KdTree tree;
  tree.dim = dim;
  std::vector<std::int32_t> order;
  for (int i = 0; i < n; ++i)
    if (!valid || valid[i]) order.push_back(i);
  if (order.empty()) return tree;
  build(tree, points, order, 0, int(order.size()));
  tree.ids = order;
  tree.coords.resize(order.size() * std::size_t(dim));
  for (std::size_t t = 0; t < order.size(); ++t)
    std::copy_n(points + std::size_t(order[t]) * std::size_t(dim), dim, &tree.coords[t * std::size_t(dim)]);
  return tree;
}

void search(const KdTree& tree, int node_id, const float* query, TopK& best) {
  const auto& node = tree.nodes[std::size_t(node_id)];
  if (node.axis < 0) {
    for (int t = node.begin; t < node.end; ++t) {
      const float* p = &tree.coords[std::size_t(t) * std::size_t(tree.dim)];
      float d = 0.f;
      for (int c = 0; c < tree.dim; ++c) d += (query[c] - p[c]) * (query[c] - p[c]);
      best.offer(d, tree.ids[std::size_t(t)]);
    }
    return;
  }
  // Every point beyond the split plane is at least (query - split)^2 away, also in float (the
  // rounding is monotone): the far side is searched unless that exceeds the k-th distance.
  // "Exceeds", not "reaches": an equal distance with a lower index would still take the place.
  const float gap = query[node.axis] - node.split;
  const bool left_first = gap <= 0.f;
  search(tree, left_first ? node.left : node.right, query, best);
  if (gap * gap <= best.bound()) search(tree, left_first ? node.right : node.left, query, best);
}

}  // namespace

void spatial_knn(const float* points, const bool* valid, int n, int dim, int k, std::int32_t* out) {
  const KdTree tree = make_tree(points, valid, n, dim);
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 64), [&](const tbb::blocked_range<int>& rows) {
    std::vector<std::uint64_t> keys(static_cast<std::size_t>(k));
    for (int i = rows.begin(); i < rows.end(); ++i) {
      TopK best(keys.data(), k);
      if (!tree.nodes.empty()) search(tree, 0, points + std::size_t(i) * std::size_t(dim), best);
      std::int32_t* row = out + std::size_t(i) * std::size_t(k);
      for (int t = 0; t < best.filled(); ++t) row[t] = best.index(t);
      // Fewer than k valid points: the invalid ones follow in ascending index.
      int filled = best.filled();
      for (int j = 0; filled < k && j < n; ++j)
        if (std::find(row, row + best.filled(), j) == row + best.filled()) row[filled++] = j;
    }
  });
}

}  // namespace glidr::model
