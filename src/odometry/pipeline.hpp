#pragma once
// KISS-ICP-class LiDAR odometry (Vizzo et al., RA-L 2023). Per frame:
//   1. deskew (optional) with the last frame-to-frame motion;
//   2. range filter, voxel downsample at 0.5 v (kept for the map) and 1.5 v (registration source);
//   3. constant-velocity guess T_world_lidar = T_world_prev * T_prev_cur (last motion);
//   4. ICP against the local map with the adaptive threshold sigma (3 sigma, kernel sigma);
//   5. update sigma with guess^-1 * pose, insert the 0.5 v frame into the map in world frame and
//      drop the voxels farther than max_range from the sensor.
// The world frame is the sensor frame of the first frame.
//
// Guarded by a mask (register_frame with the static points): the frame is registered twice from
// the same guess, all its points against the map of all points (exactly as without a mask) and
// the points a mask calls static against a map of static points. Traffic that moves with the
// sensor holds the registration of all points back (towards no motion relative to it), and a
// static world that leaves the motion unconstrained lets the registration fall short of it
// (towards the guess, from rest: no motion); either way a registration errs short. So the first
// is kept unless the static points' registration
//   - travels farther from the previous pose, by more than `guard_margin` metres;
//   - beyond the constant-velocity guess's step by no more than `guard_max_gain` (5 m/s^2 at
//     10 Hz: as far as a vehicle accelerates);
//   - and the static points pin the motion between the two: on average, their map neighbourhoods
//     are thin along it (constraint_along at least `guard_min_constraint`). Static points that
//     leave the motion along a road unconstrained (a road, facades along it) do not, and a
//     registration that slid along the road farther every frame (the guard without this test ran
//     away: experiments/guarded) is not taken.
// Then that one is taken, and only the static points join the maps. Where the mask is wrong about
// a parked car the registration stays the raw scan's.
//
// Confirmed by the map (register_confirmed with the points a mask calls static and those it calls
// dynamic): the static points are registered against the map; then each dynamic point that lands
// within `confirm_sigmas` sigma of a map point at that pose is taken as static after all (a
// parked car the map has seen in place), and the frame is registered again with those points
// too, from the first pose. Only the static and the confirmed points join the map, except on the
// first frame, where nothing can be confirmed and every point does. Traffic that moves with the
// sensor lands where the map holds no such point; a parked car that the mask calls dynamic lands
// on itself and pins the motion again (an experiment: experiments/guarded).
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
  double max_range = 100.0;           // m
  double min_range = 5.0;             // m
  double voxel_size = 1.0;            // v, m: max_range / 100
  int max_points_per_voxel = 20;      // N
  double initial_threshold = 2.0;     // sigma before any motion was measured, m
  double min_motion_th = 0.1;         // deviations up to this (m) do not update sigma
  double kernel_scale_factor = 1.0;   // Geman-McClure k = factor * sigma (older KISS-ICP: 1/3)
  bool deskew = false;                // constant-velocity motion compensation
  double guard_margin = 0.05;         // guarded registration: how much farther (m) the static points' must travel
  double guard_max_gain = 0.05;       // ... and at most this much (m) beyond the constant-velocity guess's step
  double confirm_sigmas = 1.0;        // confirmed registration: how near (sigmas) a dynamic point must land
  double guard_min_constraint = 0.1;  // ... and its points pin the motion between the two at least this much
  RegistrationOptions registration;   // 500 iterations, |dx| < 1e-4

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
  // Guarded registration: how far (m) the registration of all points and that of the static
  // points travelled from the previous pose, and whether the static points' was taken.
  double motion_all_m = 0.0, motion_static_m = 0.0;
  bool overruled = false;
  std::size_t confirmed_points = 0;  // confirmed registration: dynamic points taken as static (of the source)
};

class OdometryPipeline {
 public:
  explicit OdometryPipeline(const OdometryOptions& config = {});

  /// Registers the next frame (sensor frame points). `timestamps`, when deskewing, gives each
  /// point's time in [0, 1] of the sweep; null reads them from the azimuth (KITTI).
  FrameResult register_frame(const Points3d& frame, const std::vector<double>* timestamps = nullptr);
  FrameResult register_frame(const Scan& scan) { return register_frame(to_points(scan)); }
  /// Guarded by a mask (above): `frame` is every point, `static_points` those the mask calls
  /// static (sensor frame; deskewed by their azimuth). Use one pipeline for guarded frames only.
  FrameResult register_frame(const Points3d& frame, const Points3d& static_points);
  /// Confirmed by the map (above): the points a mask calls static and those it calls dynamic
  /// (sensor frame; deskewed by their azimuth). Use one pipeline for confirmed frames only.
  FrameResult register_confirmed(const Points3d& static_points, const Points3d& dynamic_points);

  /// T_world_lidar of every frame so far.
  const std::vector<Eigen::Matrix4d>& poses() const { return poses_; }
  /// Frames with no point left to register (none given, or none within the range filter): each
  /// was placed at its constant-velocity guess, and only such an input's score explains them.
  std::size_t empty_frames() const { return empty_frames_; }
  const VoxelHashMap& local_map() const { return map_; }
  const OdometryOptions& config() const { return config_; }
  double sigma() const { return threshold_.sigma(); }
  /// Guarded frames whose static points' registration was taken.
  std::size_t overruled_frames() const { return overruled_frames_; }

 private:
  /// A frame deskewed, range-filtered and downsampled: the points for the map (0.5 v) and the
  /// registration source (1.5 v), sensor frame.
  struct Prepared {
    Points3d map_frame, source;
  };
  Prepared prepare(const Points3d& frame, const std::vector<double>* timestamps) const;
  /// Registers `source` to `map` from `guess` with the current threshold (a rotation kept
  /// exactly orthonormal).
  RegistrationResult align(const Points3d& source, const VoxelHashMap& map, const Eigen::Matrix4d& guess) const;
  /// A frame's figures: its registration source (counted when empty) and the registration kept.
  FrameResult frame_result(const Points3d& source, const RegistrationResult& icp);
  /// Ends a frame registered at `pose` from `guess`: sigma updated, the pose and motion kept.
  void advance(const Eigen::Matrix4d& guess, const Eigen::Matrix4d& pose);
  double max_distance() const { return 3.0 * threshold_.sigma(); }                    // correspondences, m
  double kernel() const { return config_.kernel_scale_factor * threshold_.sigma(); }  // Geman-McClure's, m
  Eigen::Matrix4d guess() const;                                                      // the constant-velocity guess
  Eigen::Matrix4d previous_pose() const;  // T_world_lidar of the last frame, the identity before any

  OdometryOptions config_;
  VoxelHashMap map_, static_map_;  // static_map_: guarded frames' static points
  AdaptiveThreshold threshold_;
  std::vector<Eigen::Matrix4d> poses_;
  Eigen::Matrix4d T_prev_cur_ = Eigen::Matrix4d::Identity();  // the last frame-to-frame motion
  std::size_t empty_frames_ = 0, overruled_frames_ = 0;
};

}  // namespace glidr::odometry
