#include "odometry/rigidity.hpp"

#include <cmath>
#include <unordered_map>

namespace glidr::odometry {
namespace {

/// Exact nearest neighbour within `cap` of a point set: a hash grid of cubes of side `cap`,
/// searched over the 27 cubes around a query.
class CappedNearest {
 public:
  CappedNearest(const Points3d& points, double cap) : points_(points), cap_(cap) {
    for (std::size_t i = 0; i < points.size(); ++i) cells_[key(cell(points[i]))].push_back(i);
  }
  double distance(const Eigen::Vector3d& q) const {
    double best = cap_ * cap_;
    const Eigen::Vector3i c = cell(q);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (std::size_t i : it->second) best = std::min(best, (points_[i] - q).squaredNorm());
        }
    return std::sqrt(best);
  }

 private:
  Eigen::Vector3i cell(const Eigen::Vector3d& p) const { return (p / cap_).array().floor().cast<int>(); }
  static std::uint64_t key(const Eigen::Vector3i& c) {
    return (std::uint64_t(std::uint32_t(c.x()) & 0x1FFFFF) << 42) |
           (std::uint64_t(std::uint32_t(c.y()) & 0x1FFFFF) << 21) | std::uint64_t(std::uint32_t(c.z()) & 0x1FFFFF);
  }
  const Points3d& points_;
  double cap_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
};

}  // namespace

void RigidityMeter::add(const Points3d& frame, const Eigen::Matrix4d& T_world_lidar) {
  const Eigen::Matrix3d R = T_world_lidar.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T_world_lidar.topRightCorner<3, 1>();
  Points3d world;
  world.reserve(frame.size());
  for (const auto& p : frame) world.push_back(R * p + t);
  if (!previous_.empty() && !world.empty()) {
    const CappedNearest nearest(previous_, cap_m_);
    double squares = 0;
    for (const auto& p : world) {
      const double d = nearest.distance(p);
      squares += d * d;
    }
    sum_ += std::sqrt(squares / double(world.size()));
    ++pairs_;
  }
  previous_ = std::move(world);
}

}  // namespace glidr::odometry
