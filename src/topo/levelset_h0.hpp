#pragma once
// 0-dimensional persistence of a superlevel-set filtration on a graph: vertices enter in
// decreasing order of their value, an edge when both of its ends are in. A component is born at
// its highest vertex and dies, by the elder rule, at the vertex whose edge merges it into an
// older (higher-born) component. This is the H0 of the upper-star filtration of a simplicial
// complex, which depends on its 1-skeleton only.
//
// The authors' released GLiDR code applies it (with topologylayer's dionysus level-set layer,
// which filters -f by lower stars) to the first 16 values of each flattened tensor, laid on a
// 4 x 4 grid triangulated by scipy's Delaunay: `authors_grid_edges()` is that triangulation's
// 1-skeleton as scipy 1.10 builds it (vertex 4 * row + column).
#include <cstdint>
#include <utility>
#include <vector>

namespace glidr::topo {

struct LevelSetPair {
  std::int32_t birth = 0;   // the vertex the component was born at (its maximum)
  std::int32_t death = -1;  // the vertex it died at; -1: the essential class, which never dies
};

/// H0 of the superlevel filtration of `values` [n] on `edges` (vertex pairs). One pair per
/// component ever born, the essential ones (one per connected component of the graph) with
/// death -1; zero-length pairs (a vertex merged as it enters) are not listed. Equal values are
/// ordered by vertex index, so the result is deterministic; the multiset of (birth value, death
/// value) does not depend on that order.
std::vector<LevelSetPair> superlevel_h0(const float* values, int n, const std::vector<std::pair<int, int>>& edges);

/// The 4 x 4 grid of the authors' topology layer: grid edges and one diagonal per square.
const std::vector<std::pair<int, int>>& authors_grid_edges();

}  // namespace glidr::topo
