#pragma once
// Ray casting with Intel Embree: one scene of the static world (ground, buildings, furniture,
// vegetation) and one of the movable objects (instances of agent shapes, moved every frame).
// The dynamic scan takes the nearer of the two hits on every ray, the static scan only the
// static hit, and both share the ray's noise and dropout, so that wherever a ray hits no movable
// object the two scans are identical.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "sim/lidar.hpp"
#include "sim/town.hpp"

namespace glidr::sim {

/// One frame in sensor order: index = beam * columns + column. Range 0 means no return.
struct FramePair {
  int beams = 0, columns = 0;
  std::vector<float> dynamic_range, static_range;          // metres along the ray
  std::vector<std::uint32_t> dynamic_label, static_label;  // SemanticKITTI labels
  std::vector<float> dynamic_intensity, static_intensity;  // [0, 1]
  std::size_t rays() const { return dynamic_range.size(); }
};

class RayCaster {
 public:
  explicit RayCaster(const Town& town);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// Moves the moving agents to time t. Agents whose footprint centre is within `clear_radius`
  /// of `sensor_xy` are hidden (they would enclose the sensor).
  void set_time(double t, const Eigen::Vector2f& sensor_xy, float clear_radius = 3.f);

  /// Casts every ray of `lidar` from pose T_world_lidar; `noise_seed` makes the per-ray noise
  /// and dropout (the same seed gives the same frame). Parallel over beams (TBB).
  void cast(const LidarModel& lidar, const Eigen::Matrix4d& T_world_lidar, std::uint64_t noise_seed,
            FramePair& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Surface reflectance of a semantic class, used for the intensity channel.
float class_albedo(std::uint16_t semantic);

}  // namespace glidr::sim
