#pragma once
// KISS-ICP's registration (Vizzo et al., RA-L 2023): point-to-point
// ICP of a source frame against the voxel map, robust Gauss-Newton on SE(3).
//
// At each iteration, with the current estimate T_world_lidar, every source point s becomes
// p = T s, its correspondence q is the nearest map point in the 27 voxels around p (kept when
// |p - q| <= max_correspondence_distance = 3 sigma), the residual r = p - q and the Jacobian of
// r with respect to a left perturbation exp(dx) T is J = [I, -p^]. The Geman-McClure weight is
// w = k^2 / (k + |r|^2)^2 with k = kernel_scale (sigma). Solving
//   (sum w J^T J) dx = -(sum w J^T r)   (LDLT)
// gives T <- exp(dx) T, until |dx| < convergence_criterion or max_iterations.
// The sums run as a TBB deterministic parallel reduction, so results do not depend on the
// number of threads.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "odometry/voxel_hash_map.hpp"

namespace glidr::odometry {

struct RegistrationOptions {
  int max_iterations = 500;
  double convergence_criterion = 1e-4;  // |dx|, the 6-vector (m, rad) of one Gauss-Newton step
};

struct RegistrationResult {
  Eigen::Matrix4d T_world_lidar = Eigen::Matrix4d::Identity();
  int iterations = 0;               // Gauss-Newton steps taken
  std::size_t correspondences = 0;  // in the last step
  bool converged = false;           // |dx| fell below the criterion
};

/// Registers `source_lidar` (sensor frame) to `map` starting from `initial_guess`
/// (T_world_lidar). An empty map or source returns the guess unchanged.
RegistrationResult align_points_to_map(const std::vector<Eigen::Vector3d>& source_lidar, const VoxelHashMap& map,
                                       const Eigen::Matrix4d& initial_guess, double max_correspondence_distance,
                                       double kernel_scale, const RegistrationOptions& options = {});

/// How much `source_lidar` at `T_world_lidar` pins a translation along `direction` (world frame,
/// any length): over its points with at least 5 map points within `radius`, the mean of
/// (n . d)^2, n the normal of those map points (their covariance's least eigenvector) and d the
/// unit direction, weighted by their planarity (lambda_2 - lambda_1) / lambda_3 (eigenvalues
/// ascending: 1 on a plane, 0 on a line or a ball). A point on a surface across d counts 1
/// (sliding along d moves it off the map), one on a surface along d 0. In [0, 1]; NaN where no
/// point has a neighbourhood with a plane in it.
double constraint_along(const std::vector<Eigen::Vector3d>& source_lidar, const VoxelHashMap& map,
                        const Eigen::Matrix4d& T_world_lidar, const Eigen::Vector3d& direction, double radius);

}  // namespace glidr::odometry
