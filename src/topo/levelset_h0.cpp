#include "topo/levelset_h0.hpp"

#include <algorithm>
#include <numeric>

namespace glidr::topo {

std::vector<LevelSetPair> superlevel_h0(const float* values, int n, const std::vector<std::pair<int, int>>& edges) {
  std::vector<int> order(static_cast<std::size_t>(n)), rank(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return values[a] > values[b]; });
  for (int r = 0; r < n; ++r) rank[std::size_t(order[std::size_t(r)])] = r;
  std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(n));
  for (const auto& [a, b] : edges) {
    neighbours[std::size_t(a)].push_back(b);
    neighbours[std::size_t(b)].push_back(a);
  }
  // Union-find whose root is each component's birth vertex (its earliest, highest vertex).
  std::vector<int> parent(static_cast<std::size_t>(n), -1);
  auto find = [&](int v) {
    while (parent[std::size_t(v)] != v) v = parent[std::size_t(v)] = parent[std::size_t(parent[std::size_t(v)])];
    return v;
  };
  std::vector<LevelSetPair> pairs;
  for (int v : order) {
    parent[std::size_t(v)] = v;
    bool born = true;  // v starts a component unless an earlier neighbour takes it in
    for (int w : neighbours[std::size_t(v)]) {
      if (parent[std::size_t(w)] < 0) continue;  // not in the filtration yet
      const int rv = find(v), rw = find(w);
      if (rv == rw) continue;
      if (rv == v && born) {  // v joins the component of its first earlier neighbour: no pair
        parent[std::size_t(v)] = rw;
        born = false;
        continue;
      }
      // Two components meet at v: the younger (later-born) one dies here.
      const int elder = rank[std::size_t(rv)] < rank[std::size_t(rw)] ? rv : rw;
      const int younger = elder == rv ? rw : rv;
      pairs.push_back({younger, v});
      parent[std::size_t(younger)] = elder;
    }
  }
  for (int v = 0; v < n; ++v)
    if (find(v) == v) pairs.push_back({v, -1});
  return pairs;
}

const std::vector<std::pair<int, int>>& authors_grid_edges() {
  static const std::vector<std::pair<int, int>> edges = [] {
    std::vector<std::pair<int, int>> e;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        if (c < 3) e.push_back({4 * r + c, 4 * r + c + 1});
        if (r < 3) e.push_back({4 * r + c, 4 * (r + 1) + c});
      }
    // scipy 1.10's Delaunay triangulation of the grid points (column, row) chooses these diagonals.
    const std::pair<int, int> diagonals[] = {{0, 5},  {2, 5},  {2, 7},  {4, 9},  {6, 9},
                                             {7, 10}, {9, 12}, {9, 14}, {11, 14}};
    e.insert(e.end(), std::begin(diagonals), std::end(diagonals));
    return e;
  }();
  return edges;
}

}  // namespace glidr::topo
