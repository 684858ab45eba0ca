#pragma once
// How consistently the consecutive frames of a sequence describe one rigid scene, whatever an
// odometry makes of them: each point of frame t+1, moved by the true relative motion into frame
// t, against the nearest point of frame t. A drifting input is then explained, not only scored
// (the network's points can be right on average and still not rigid from frame to frame).
#include <Eigen/Core>
#include <cstddef>

#include "core/points.hpp"

namespace glidr::odometry {

class RigidityMeter {
 public:
  /// Distances are capped at `cap_m` (occlusions and newly seen surfaces count as the cap).
  explicit RigidityMeter(double cap_m = 1.0) : cap_m_(cap_m) {}
  /// The next frame's points (LiDAR frame) and its true pose T_world_lidar.
  void add(const Points3d& frame, const Eigen::Matrix4d& T_world_lidar);
  /// The RMS capped nearest-neighbour distance of a frame's points to the previous frame's,
  /// averaged over the frame pairs (metres; 0 before the second frame).
  double rigidity_m() const { return pairs_ ? sum_ / double(pairs_) : 0.0; }

 private:
  double cap_m_;
  Points3d previous_;  // in the world frame
  std::size_t pairs_ = 0;
  double sum_ = 0;
};

}  // namespace glidr::odometry
