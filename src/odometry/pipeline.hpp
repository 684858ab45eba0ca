#pragma once
// KISS-ICP-class LiDAR odometry (Vizzo et al., RA-L 2023). Per frame:
//   1. deskew (optional) with the last frame-to-frame motion;
//   2. range filter, voxel downsample at 0.5 v (kept for the map) and 1.5 v (registration source);
//   3. constant-velocity guess T_world_lidar = T_world_prev * T_prev_cur (last motion);
//   4. ICP against the local map with the adaptive threshold sigma (3 sigma, kernel sigma);
//   5. update sigma with guess^-1 * pose, insert the 0.5 v frame into the map in world frame and
//      drop the voxels farther than max_range from the sensor.
// The world frame is the sensor frame of the first frame.
#include <Eigen/Core>
#include <vector>

#include "data/kitti.hpp"
#include "odometry/adaptive_threshold.hpp"
#include "odometry/preprocessing.hpp"
#include "odometry/registration.hpp"
#include "odometry/voxel_hash_map.hpp"

namespace glidr::odometry {

/// KISS-ICP's defaults. min_range is 5 m, as KISS-ICP first shipped it: on KITTI this drops the
/// returns of the ego car and its roof rack, and the innermost ground rings, dense but of little
/// use to the registration; 0 keeps everything.
struct OdometryOptions {
  double max_range = 100.0;          // m
  double min_range = 5.0;            // m
  double voxel_size = 1.0;           // v, m: max_range / 100
  int max_points_per_voxel = 20;     // N
  double initial_threshold = 2.0;    // sigma before any motion was measured, m
  double min_motion_th = 0.1;        // deviations up to this (m) do not update sigma
  double kernel_scale_factor = 1.0;  // Geman-McClure k = factor * sigma (older KISS-ICP: 1/3)
  bool deskew = false;               // constant-velocity motion compensation
  RegistrationOptions registration;  // 500 iterations, |dx| < 1e-4

  /// Throws Error naming the first field out of range.
  void validate() const;
};

/// What one frame's registration did.
struct FrameResult {
  Eigen::Matrix4d T_world_lidar = Eigen::Matrix4d::Identity();
  int iterations = 0;               // ICP steps; 0 for the first frame
  std::size_t source_points = 0;    // after the 1.5 v downsample
  std::size_t correspondences = 0;  // in the last ICP step
  double sigma = 0.0;               // the threshold the frame was registered with, m
};

class OdometryPipeline {
 public:
  explicit OdometryPipeline(const OdometryOptions& config = {});

  /// Registers the next frame (sensor frame points). `timestamps`, when deskewing, gives each
  /// point's time in [0, 1] of the sweep; null reads them from the azimuth (KITTI).
  FrameResult register_frame(const Points3d& frame, const std::vector<double>* timestamps = nullptr);
  FrameResult register_frame(const Scan& scan) { return register_frame(to_points(scan)); }

  /// T_world_lidar of every frame so far.
  const std::vector<Eigen::Matrix4d>& poses() const { return poses_; }
  /// Frames with no point left to register (none given, or none within the range filter): each
  /// was placed at its constant-velocity guess, and only such an input's score explains them.
  std::size_t empty_frames() const { return empty_frames_; }
  const VoxelHashMap& local_map() const { return map_; }
  const OdometryOptions& config() const { return config_; }
  double sigma() const { return threshold_.sigma(); }

 private:
  OdometryOptions config_;
  VoxelHashMap map_;
  AdaptiveThreshold threshold_;
  std::vector<Eigen::Matrix4d> poses_;
  Eigen::Matrix4d T_prev_cur_ = Eigen::Matrix4d::Identity();  // the last frame-to-frame motion
  std::size_t empty_frames_ = 0;
};

}  // namespace glidr::odometry
