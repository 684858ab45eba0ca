#include "odometry/preprocessing.hpp"

#include <cmath>
#include <stdexcept>

#include <tbb/parallel_for.h>

#include "odometry/se3.hpp"
#include "odometry/voxel_hash_map.hpp"

namespace glidr::odometry {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

Points to_points(const data::Scan& scan) {
  Points points;
  points.reserve(scan.size());
  for (const data::PointXYZI& p : scan) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) points.emplace_back(p.x, p.y, p.z);
  }
  return points;
}

Points range_filter(const Points& points, double min_range, double max_range) {
  const double min_sq = min_range * min_range, max_sq = max_range * max_range;
  Points kept;
  kept.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    const double r2 = p.squaredNorm();
    if (r2 > min_sq && r2 < max_sq) kept.push_back(p);
  }
  return kept;
}

Points voxel_downsample(const Points& points, double voxel_size) {
  if (!(voxel_size > 0.0)) throw std::invalid_argument("voxel_downsample: voxel size must be positive");
  const double inverse = 1.0 / voxel_size;
  VoxelTable seen;
  seen.reserve(points.size() / 4);  // a dense scan fills about one voxel for every 4 to 10 points
  Points kept;
  kept.reserve(points.size() / 4);
  for (const Eigen::Vector3d& p : points) {
    if (seen.emplace(voxel_of(p, inverse), std::uint32_t(kept.size())).second) kept.push_back(p);
  }
  return kept;
}

std::vector<double> azimuth_timestamps(const Points& points) {
  std::vector<double> times;
  times.reserve(points.size());
  for (const Eigen::Vector3d& p : points) times.push_back(0.5 * (1.0 - std::atan2(p.y(), p.x()) / kPi));
  return times;
}

Points deskew(const Points& points, const std::vector<double>& timestamps, const Eigen::Matrix4d& T_prev_cur) {
  if (timestamps.size() != points.size()) throw std::invalid_argument("deskew: one timestamp per point expected");
  const Vector6d velocity = se3_log(T_prev_cur);  // motion per sweep
  Points corrected(points.size());
  tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
    const Eigen::Matrix4d T = se3_exp((timestamps[i] - 0.5) * velocity);
    corrected[i] = T.topLeftCorner<3, 3>() * points[i] + T.topRightCorner<3, 1>();
  });
  return corrected;
}

Points transform_points(const Points& points, const Eigen::Matrix4d& T) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  Points out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) out[i] = R * points[i] + t;
  return out;
}

}  // namespace glidr::odometry
