#include "odometry/registration.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <limits>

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

double constraint_along(const std::vector<Eigen::Vector3d>& source_lidar, const VoxelHashMap& map,
                        const Eigen::Matrix4d& T_world_lidar, const Eigen::Vector3d& direction, double radius) {
  struct Sum {
    double constraint = 0.0, weight = 0.0;
  };
  const Eigen::Vector3d d = direction.normalized();
  const Eigen::Matrix3d R = T_world_lidar.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T_world_lidar.topRightCorner<3, 1>();
  const Sum sum = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, source_lidar.size(), kGrain), Sum{},
      [&](const tbb::blocked_range<std::size_t>& range, Sum partial) {
        std::vector<Eigen::Vector3d> near;
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          near.clear();
          if (map.neighbours(R * source_lidar[i] + t, radius, near) < 5) continue;
          Eigen::Vector3d mean = Eigen::Vector3d::Zero();
          for (const auto& q : near) mean += q;
          mean /= static_cast<double>(near.size());
          Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
          for (const auto& q : near) C.noalias() += (q - mean) * (q - mean).transpose();
          const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(C);
          const Eigen::Vector3d lambda = eigen.eigenvalues();  // ascending
          if (!(lambda(2) > 0.0)) continue;
          const double planarity = (lambda(1) - lambda(0)) / lambda(2), along = d.dot(eigen.eigenvectors().col(0));
          partial.constraint += planarity * along * along;
          partial.weight += planarity;
        }
        return partial;
      },
      [](Sum a, const Sum& b) {
        a.constraint += b.constraint;
        a.weight += b.weight;
        return a;
      });
  return sum.weight > 0.0 ? sum.constraint / sum.weight : std::numeric_limits<double>::quiet_NaN();
}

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
