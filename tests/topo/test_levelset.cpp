// Superlevel-set H0 on a graph against a naive oracle that recomputes the components of every
// superlevel set from scratch, on hand-made and random 4 x 4 grids.
#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "test_util.hpp"
#include "topo/levelset_h0.hpp"

namespace glidr::topo {
namespace {

/// (birth value, death value) of every pair, death NaN for the essential ones, zero-length pairs
/// dropped, sorted: the diagram as a multiset.
std::multiset<std::pair<double, double>> diagram(const std::vector<LevelSetPair>& pairs,
                                                 const std::vector<float>& values) {
  std::multiset<std::pair<double, double>> out;
  for (const auto& p : pairs) {
    const double birth = values[std::size_t(p.birth)];
    const double death = p.death < 0 ? -1e30 : values[std::size_t(p.death)];
    if (birth != death) out.insert({birth, death});
  }
  return out;
}

/// The oracle: after each vertex enters (in decreasing value, ties by index), the components of
/// the vertices in so far by breadth-first search, each named by its highest vertex. A component
/// name that disappears when vertex v enters died at v.
std::vector<LevelSetPair> naive_superlevel_h0(const std::vector<float>& values,
                                              const std::vector<std::pair<int, int>>& edges) {
  const int n = int(values.size());
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return values[std::size_t(a)] > values[std::size_t(b)]; });
  std::vector<int> rank(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) rank[std::size_t(order[std::size_t(r)])] = r;
  auto components = [&](int entered) {  // vertex -> name of its component, over order[0..entered]
    std::map<int, int> name;
    for (int r = 0; r <= entered; ++r) {
      const int start = order[std::size_t(r)];
      if (name.count(start)) continue;
      std::vector<int> members = {start}, queue = {start};
      std::set<int> seen = {start};
      while (!queue.empty()) {
        const int v = queue.back();
        queue.pop_back();
        for (const auto& [a, b] : edges) {
          const int w = a == v ? b : b == v ? a : -1;
          if (w < 0 || rank[std::size_t(w)] > entered || seen.count(w)) continue;
          seen.insert(w);
          members.push_back(w);
          queue.push_back(w);
        }
      }
      const int eldest = *std::min_element(members.begin(), members.end(),
                                           [&](int a, int b) { return rank[std::size_t(a)] < rank[std::size_t(b)]; });
      for (int m : members) name[m] = eldest;
    }
    return name;
  };
  std::vector<LevelSetPair> pairs;
  std::set<int> alive;
  for (int r = 0; r < n; ++r) {
    const auto name = components(r);
    std::set<int> now;
    for (const auto& [v, c] : name) now.insert(c);
    for (int c : alive)
      if (!now.count(c)) pairs.push_back({c, order[std::size_t(r)]});
    alive = now;
  }
  for (int c : alive) pairs.push_back({c, -1});
  return pairs;
}

TEST(SuperlevelH0, ThreePeaksInAFlatField) {
  std::vector<float> values(16, 1.f);
  values[0] = 9;
  values[3] = 8;
  values[12] = 7;
  const auto pairs = superlevel_h0(values.data(), 16, authors_grid_edges());
  const std::multiset<std::pair<double, double>> expected = {{9, -1e30}, {8, 1}, {7, 1}};
  EXPECT_EQ(diagram(pairs, values), expected);
}

TEST(SuperlevelH0, MatchesTheNaiveOracleOnRandomGrids) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> level(0, 5);  // few levels: many ties
  std::normal_distribution<float> normal;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<float> values(16);
    for (auto& v : values) v = trial % 2 ? float(level(rng)) : normal(rng);
    const auto ours = superlevel_h0(values.data(), 16, authors_grid_edges());
    const auto oracle = naive_superlevel_h0(values, authors_grid_edges());
    EXPECT_EQ(diagram(ours, values), diagram(oracle, values)) << "trial " << trial;
  }
}

TEST(SuperlevelH0, OneEssentialClassPerComponentOfTheGraph) {
  const std::vector<float> values = {3, 1, 2, 5, 4};
  const std::vector<std::pair<int, int>> edges = {{0, 1}, {1, 2}, {3, 4}};  // {0, 1, 2} and {3, 4}
  const auto pairs = superlevel_h0(values.data(), 5, edges);
  EXPECT_EQ(diagram(pairs, values), (std::multiset<std::pair<double, double>>{{5, -1e30}, {3, -1e30}, {2, 1}}));
  EXPECT_EQ(diagram(pairs, values), diagram(naive_superlevel_h0(values, edges), values));
}

TEST(SuperlevelH0, TheAuthorsGridIsATriangulatedFourByFour) {
  const auto& edges = authors_grid_edges();
  EXPECT_EQ(edges.size(), 24u + 9u);  // 24 grid edges, one diagonal per square
  std::set<std::pair<int, int>> unique;
  for (auto [a, b] : edges) {
    EXPECT_LT(std::max(a, b), 16);
    EXPECT_LE(std::abs(a % 4 - b % 4), 1);
    EXPECT_LE(std::abs(a / 4 - b / 4), 1);
    unique.insert({std::min(a, b), std::max(a, b)});
  }
  EXPECT_EQ(unique.size(), edges.size());
}

}  // namespace
}  // namespace glidr::topo
