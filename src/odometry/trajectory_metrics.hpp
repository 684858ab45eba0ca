#pragma once
// Trajectory errors of an estimate P against ground truth Q, poses T_world_lidar frame by frame
// (as evo computes them):
//   ATE  (evo's APE, translation part): Umeyama SE(3) alignment (no scale) of the estimated
//        positions onto the true ones, then the RMSE of the position errors, metres;
//   RPE  E_i = (Q_i^-1 Q_{i+d})^-1 (P_i^-1 P_{i+d}): RMSE of |trans(E_i)| (m) and of
//        angle(E_i) (degrees);
//   KITTI devkit: segments of 100, 200, ..., 800 m (path length along the ground truth) starting
//        every 10 frames; E = (P_a^-1 P_b)^-1 (Q_a^-1 Q_b), translational error |trans(E)| / length
//        in percent and rotational error angle(E) / length in degrees per 100 m, averaged over
//        all segments (the devkit's "average over all sequences" of one sequence).
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace glidr::odometry {

using Trajectory = std::vector<Eigen::Matrix4d>;

/// The rigid transform T_target_source minimising sum |T p_i - q_i|^2 over paired points
/// (Umeyama 1991 without scale; a reflection is never returned). At least one pair.
Eigen::Matrix4d umeyama_alignment(const std::vector<Eigen::Vector3d>& source,
                                  const std::vector<Eigen::Vector3d>& target);

struct AbsoluteTrajectoryError {
  double rmse_m = 0.0, mean_m = 0.0, max_m = 0.0;
  Eigen::Matrix4d T_gt_estimate = Eigen::Matrix4d::Identity();  // the alignment applied
};
/// Estimate and ground truth have the same length (throws Error otherwise).
AbsoluteTrajectoryError absolute_trajectory_error(const Trajectory& estimate, const Trajectory& ground_truth);

struct RelativePoseError {
  double trans_rmse_m = 0.0;
  double rot_rmse_deg = 0.0;
  std::size_t pairs = 0;  // frames - delta
};
RelativePoseError relative_pose_error(const Trajectory& estimate, const Trajectory& ground_truth,
                                      std::size_t delta = 1);

struct KittiSegmentErrors {
  double t_err_pct = 0.0;           // mean translational error, %
  double r_err_deg_per_100m = 0.0;  // mean rotational error, deg / 100 m
  std::size_t segments = 0;         // 0 when the ground truth is shorter than 100 m
};
KittiSegmentErrors kitti_segment_errors(const Trajectory& estimate, const Trajectory& ground_truth,
                                        std::size_t step_frames = 10);

/// How far a trajectory went: the sum of its frame-to-frame translations, metres.
double path_length_m(const Trajectory& poses);

/// The RMS over frames of the distance between the two trajectories' positions, each taken
/// relative to its own first pose (T_0^-1 T_i) and not aligned: how far behind (or astray) an
/// estimate falls, which alignment would hide when it barely moves.
double position_gap_rms_m(const Trajectory& estimate, const Trajectory& reference);

/// All three against one ground truth, the distances and the gap, and the estimate aligned onto
/// it (for pictures).
struct TrajectoryScore {
  std::size_t frames = 0;
  double distance_m = 0, reference_distance_m = 0;  // path_length_m of each
  double gap_rms_m = 0;                             // position_gap_rms_m
  AbsoluteTrajectoryError ate;
  RelativePoseError rpe;  // delta 1 frame
  KittiSegmentErrors kitti;
  Trajectory aligned;  // T_gt_estimate * each estimated pose
};
TrajectoryScore score_trajectory(const Trajectory& estimate, const Trajectory& ground_truth);

/// KITTI ground truth is T_world_cam0 of the left camera. With Tr = T_cam0_velo, the LiDAR poses
/// are T_world'_lidar = Tr^-1 * T_world_cam0 * Tr, in a world frame world' = the camera world
/// re-expressed in LiDAR axes. KITTI's first pose is the identity, so world' is the LiDAR frame of
/// frame 0, the odometry's world.
Trajectory camera_to_lidar_poses(const Trajectory& T_world_cam0, const Eigen::Matrix4d& T_cam0_velo);

}  // namespace glidr::odometry
