#include "odometry/preprocessing.hpp"

#include <cmath>

#include <tbb/parallel_for.h>

#include "core/error.hpp"
#include "data/projection.hpp"
#include "odometry/se3.hpp"
#include "odometry/voxel_hash_map.hpp"

namespace glidr::odometry {
namespace {}  // namespace

Points3d to_points(const Scan& scan) {
  Points3d points;
  points.reserve(scan.size());
  for (const PointXYZI& p : scan) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) points.emplace_back(p.x, p.y, p.z);
  }
  return points;
}

Points3d range_filter(const Points3d& points, double min_range, double max_range) {
  const double min_sq = min_range * min_range, max_sq = max_range * max_range;
  Points3d kept;
  kept.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    const double r2 = p.squaredNorm();
    if (r2 > min_sq && r2 < max_sq) kept.push_back(p);
  }
  return kept;
}

Points3d voxel_downsample(const Points3d& points, double voxel_size) {
  if (!(voxel_size > 0.0)) throw Error("voxel_downsample: voxel size must be positive");
  const double inverse = 1.0 / voxel_size;
  VoxelTable seen;
  seen.reserve(points.size() / 4);  // a dense scan fills about one voxel for every 4 to 10 points
  Points3d kept;
  kept.reserve(points.size() / 4);
  for (const Eigen::Vector3d& p : points) {
    if (seen.emplace(voxel_of(p, inverse), std::uint32_t(kept.size())).second) kept.push_back(p);
  }
  return kept;
}

std::vector<double> azimuth_timestamps(const Points3d& points) {
  std::vector<double> times;
  times.reserve(points.size());
  for (const Eigen::Vector3d& p : points) times.push_back(data::column_fraction(p.x(), p.y()));
  return times;
}

Points3d deskew(const Points3d& points, const std::vector<double>& timestamps, const Eigen::Matrix4d& T_prev_cur) {
  if (timestamps.size() != points.size()) throw Error("deskew: one timestamp per point expected");
  const Vector6d velocity = se3_log(T_prev_cur);  // motion per sweep
  Points3d corrected(points.size());
  tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
    const Eigen::Matrix4d T = se3_exp((timestamps[i] - 0.5) * velocity);
    corrected[i] = T.topLeftCorner<3, 3>() * points[i] + T.topRightCorner<3, 1>();
  });
  return corrected;
}

Points3d transform_points(const Points3d& points, const Eigen::Matrix4d& T) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  Points3d out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) out[i] = R * points[i] + t;
  return out;
}

}  // namespace glidr::odometry
