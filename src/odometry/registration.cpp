#include "odometry/registration.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <Eigen/Cholesky>

#include "odometry/se3.hpp"

namespace glidr::odometry {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct NormalEquations {
  Matrix6d JTJ = Matrix6d::Zero();
  Vector6d JTr = Vector6d::Zero();
  std::size_t correspondences = 0;

  NormalEquations& operator+=(const NormalEquations& o) {
    JTJ += o.JTJ;
    JTr += o.JTr;
    correspondences += o.correspondences;
    return *this;
  }
};

/// Points3d per reduction task: large enough to amortise a task, small enough to balance 2-16 cores.
constexpr std::size_t kGrain = 512;

NormalEquations build_normal_equations(const std::vector<Eigen::Vector3d>& source, const Eigen::Matrix4d& T,
                                       const VoxelHashMap& map, double max_distance, double kernel) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  const double max_distance_sq = max_distance * max_distance;
  const double kernel_sq = kernel * kernel;
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, source.size(), kGrain), NormalEquations{},
      [&](const tbb::blocked_range<std::size_t>& range, NormalEquations sums) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          const Eigen::Vector3d p = R * source[i] + t;
          Eigen::Vector3d q;
          double d2 = 0.0;
          if (!map.nearest(p, q, d2) || d2 > max_distance_sq) continue;
          const Eigen::Vector3d r = p - q;
          const double w = kernel_sq / ((kernel + d2) * (kernel + d2));  // Geman-McClure, |r|^2 = d2
          Eigen::Matrix<double, 3, 6> J;
          J << Eigen::Matrix3d::Identity(), -hat(p);
          sums.JTJ.noalias() += w * J.transpose() * J;
          sums.JTr.noalias() += w * J.transpose() * r;
          ++sums.correspondences;
        }
        return sums;
      },
      [](NormalEquations a, const NormalEquations& b) { return a += b; });
}

}  // namespace

RegistrationResult align_points_to_map(const std::vector<Eigen::Vector3d>& source_lidar, const VoxelHashMap& map,
                                       const Eigen::Matrix4d& initial_guess, double max_correspondence_distance,
                                       double kernel_scale, const RegistrationOptions& options) {
  RegistrationResult result;
  result.T_world_lidar = initial_guess;
  if (map.empty() || source_lidar.empty()) return result;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    const NormalEquations eq =
        build_normal_equations(source_lidar, result.T_world_lidar, map, max_correspondence_distance, kernel_scale);
    result.iterations = iteration + 1;
    result.correspondences = eq.correspondences;
    if (eq.correspondences < 6) break;  // too few to constrain 6 degrees of freedom
    const Vector6d dx = eq.JTJ.ldlt().solve(-eq.JTr);
    result.T_world_lidar = se3_exp(dx) * result.T_world_lidar;
    if (dx.norm() < options.convergence_criterion) {
      result.converged = true;
      break;
    }
  }
  return result;
}

}  // namespace glidr::odometry
