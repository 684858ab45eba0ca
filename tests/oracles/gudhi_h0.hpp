#pragma once
// GUDHI's Rips persistence, dimension 0: the oracle for glidr::topo::persistence_h0 in tests and
// the baseline in benchmarks.
#include <iostream>  // GUDHI 3.7 uses std::cout without including it

#include <gudhi/Persistent_cohomology.h>
#include <gudhi/Rips_complex.h>
#include <gudhi/Simplex_tree.h>
#include <gudhi/distance_functions.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace glidr::test {

/// Finite 0-dim deaths of the Rips filtration of row-major [n, dim] points, ascending.
inline std::vector<double> gudhi_h0_deaths(const float* points, int n, int dim) {
  using SimplexTree = Gudhi::Simplex_tree<>;  // double filtration values
  using Rips = Gudhi::rips_complex::Rips_complex<SimplexTree::Filtration_value>;
  using Field = Gudhi::persistent_cohomology::Field_Zp;
  std::vector<std::vector<double>> cloud(static_cast<std::size_t>(n),
                                         std::vector<double>(static_cast<std::size_t>(dim)));
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < dim; ++c)
      cloud[std::size_t(i)][std::size_t(c)] = points[std::size_t(i) * std::size_t(dim) + std::size_t(c)];
  Rips rips(cloud, std::numeric_limits<double>::infinity(), Gudhi::Euclidean_distance());
  SimplexTree tree;
  rips.create_complex(tree, 1);
  Gudhi::persistent_cohomology::Persistent_cohomology<SimplexTree, Field> pcoh(tree);
  pcoh.init_coefficients(2);
  pcoh.compute_persistent_cohomology(0.0);
  std::vector<double> deaths;
  for (const auto& [birth, death] : pcoh.intervals_in_dimension(0)) {
    (void)birth;
    if (std::isfinite(death)) deaths.push_back(death);
  }
  std::sort(deaths.begin(), deaths.end());
  return deaths;
}

}  // namespace glidr::test
