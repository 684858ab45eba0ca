#pragma once
// Exact 0-dimensional persistent homology of a point set under the Vietoris-Rips filtration.
//
// Every vertex is born at 0; two components merge when the filtration reaches the length of an
// edge joining them, so the finite deaths are exactly the edge lengths of a Euclidean minimum
// spanning tree (Kruskal's argument), and one class never dies. We compute the MST with Prim's
// algorithm on the dense distance matrix: O(N^2) after the Gram matrix, which for high
// dimensions is one sgemm (OpenBLAS, threaded). No Torch.
#include <cstdint>
#include <vector>

namespace glidr::topo {

struct PersistencePair {
  float birth = 0.f;
  float death = 0.f;  // finite; the essential class is not listed
};

struct MstEdge {
  std::int32_t a = 0, b = 0;  // point indices
  float length = 0.f;         // Euclidean, recomputed exactly from the points
};

struct H0Result {
  std::vector<PersistencePair> pairs;  // N - 1 finite pairs, deaths ascending
  std::vector<MstEdge> edges;          // the MST edges, in the same order as `pairs`
  /// L_topo: the total persistence of the finite classes (the sum of the deaths).
  double total_persistence() const;
};

/// H0 of `n` points of dimension `dim`, row-major [n, dim]. Points flagged false in `valid`
/// (optional, length n) are left out. Fewer than two points give no finite pair.
H0Result persistence_h0(const float* points, int n, int dim, const std::vector<bool>* valid = nullptr);

}  // namespace glidr::topo
