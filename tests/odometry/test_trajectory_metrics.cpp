// ATE, RPE and KITTI segment errors against hand-computed oracles; KITTI camera poses to LiDAR poses.
#include "core/error.hpp"
#include "odometry/se3.hpp"
#include "odometry/trajectory_metrics.hpp"
#include "scene.hpp"
#include "test_util.hpp"

namespace glidr::odometry {
namespace {

using namespace test;

// ---- Trajectory metrics -----------------------------------------------------------------------

TEST(TrajectoryMetrics, IdenticalTrajectoriesHaveNoError) {
  const Trajectory t = wavy_trajectory(300);
  EXPECT_NEAR(absolute_trajectory_error(t, t).rmse_m, 0.0, 1e-9);
  const auto rpe = relative_pose_error(t, t);
  EXPECT_EQ(rpe.pairs, 299u);
  EXPECT_NEAR(rpe.trans_rmse_m, 0.0, 1e-9);
  EXPECT_NEAR(rpe.rot_rmse_deg, 0.0, 1e-6);
  const auto kitti = kitti_segment_errors(t, t);
  EXPECT_GT(kitti.segments, 0u);
  EXPECT_NEAR(kitti.t_err_pct, 0.0, 1e-9);
  EXPECT_NEAR(kitti.r_err_deg_per_100m, 0.0, 1e-6);
}

TEST(TrajectoryMetrics, PathLengthAndPositionGapByHand) {
  auto at = [](double x, double y) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T(0, 3) = x;
    T(1, 3) = y;
    return T;
  };
  // The reference goes 3 m then 4 m sideways; the estimate, started elsewhere, only 1 m forward.
  const Trajectory reference = {at(0, 0), at(3, 0), at(3, 4)};
  const Trajectory estimate = {at(10, 10), at(11, 10), at(11, 10)};
  EXPECT_DOUBLE_EQ(path_length_m(reference), 7.0);
  EXPECT_DOUBLE_EQ(path_length_m(estimate), 1.0);
  // Gaps from the own first poses: 0, |(1,0) - (3,0)| = 2, |(1,0) - (3,4)| = sqrt(20).
  EXPECT_NEAR(position_gap_rms_m(estimate, reference), std::sqrt((0.0 + 4.0 + 20.0) / 3.0), 1e-12);
  EXPECT_EQ(position_gap_rms_m(reference, reference), 0.0);
  const auto score = score_trajectory(estimate, reference);
  EXPECT_DOUBLE_EQ(score.distance_m, 1.0);
  EXPECT_DOUBLE_EQ(score.reference_distance_m, 7.0);
  EXPECT_THROW(position_gap_rms_m(estimate, Trajectory(2, Eigen::Matrix4d::Identity())), Error);
}

TEST(TrajectoryMetrics, AteIgnoresARigidTransformOfTheEstimate) {
  const Trajectory truth = wavy_trajectory(100);
  Trajectory noisy = truth;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (auto& T : noisy)
    T.topRightCorner<3, 1>() += Eigen::Vector3d{noise(rng), noise(rng), noise(rng)};  // braces: in order
  const double ate = absolute_trajectory_error(noisy, truth).rmse_m;
  EXPECT_GT(ate, 0.1);
  EXPECT_LT(ate, 0.2);  // about sqrt(3) * 0.1
  const Eigen::Matrix4d G = pose(rot(1.3, {1, -1, 2}), {100, -20, 7});
  Trajectory moved;
  for (const auto& T : noisy) moved.push_back(G * T);
  const auto aligned = absolute_trajectory_error(moved, truth);
  EXPECT_NEAR(aligned.rmse_m, ate, 1e-9);
  EXPECT_TRUE((aligned.T_gt_estimate * G).isApprox(absolute_trajectory_error(noisy, truth).T_gt_estimate, 1e-9));
  EXPECT_THROW(absolute_trajectory_error(moved, wavy_trajectory(99)), Error);
}

TEST(TrajectoryMetrics, RpeOfATinyTrajectoryByHand) {
  // Truth: 0, 1, 2 m along x. Estimate: P1 = (yaw 3 deg, x 1.1), P2 = (yaw 3 deg, x 2.0).
  // E0 = Q01^-1 P01 = (yaw 3 deg, x 0.1); E1 = translation Rz(-3 deg) (0.9, 0, 0) - (1, 0, 0).
  const Trajectory truth = {translation(0), translation(1), translation(2)};
  const Trajectory estimate = {translation(0), pose(rot(3 * kDeg, {0, 0, 1}), {1.1, 0, 0}),
                               pose(rot(3 * kDeg, {0, 0, 1}), {2.0, 0, 0})};
  const auto rpe = relative_pose_error(estimate, truth);
  EXPECT_EQ(rpe.pairs, 2u);
  const double e1_sq = 1.81 - 1.8 * std::cos(3 * kDeg);
  EXPECT_NEAR(rpe.trans_rmse_m, std::sqrt((0.01 + e1_sq) / 2.0), 1e-12);
  EXPECT_NEAR(rpe.rot_rmse_deg, 3.0 / std::sqrt(2.0), 1e-9);
  const auto rpe2 = relative_pose_error(estimate, truth, 2);
  EXPECT_EQ(rpe2.pairs, 1u);
  EXPECT_NEAR(rpe2.trans_rmse_m, 0.0, 1e-12);
  EXPECT_NEAR(rpe2.rot_rmse_deg, 3.0, 1e-9);
}

TEST(TrajectoryMetrics, KittiSegmentsOnAStraightLineWithAOnePercentScaleError) {
  // 1001 frames 1 m apart (a hair more, so a segment of L m ends exactly L frames on).
  Trajectory truth, estimate, drifting;
  const double step = 1.0 + 1e-9, yaw_rate = 0.002;  // rad / m for the second estimate
  for (int i = 0; i <= 1000; ++i) {
    truth.push_back(translation(step * i));
    estimate.push_back(translation(1.01 * step * i));
    drifting.push_back(pose(rot(yaw_rate * step * i, {0, 0, 1}), {step * i, 0, 0}));
  }
  const auto errors = kitti_segment_errors(estimate, truth);
  // Starts every 10 frames with start + L <= 1000: 91 + 81 + ... + 21 segments.
  EXPECT_EQ(errors.segments, 448u);
  EXPECT_NEAR(errors.t_err_pct, 1.0, 1e-6);
  EXPECT_NEAR(errors.r_err_deg_per_100m, 0.0, 1e-9);
  EXPECT_NEAR(kitti_segment_errors(drifting, truth).r_err_deg_per_100m, yaw_rate * 100.0 / kDeg, 1e-6);
  EXPECT_EQ(kitti_segment_errors(Trajectory(50, translation(0)), Trajectory(50, translation(0))).segments, 0u);
}

TEST(TrajectoryMetrics, KittiCameraPosesBecomeLidarPoses) {
  // Tr of KITTI odometry sequence 00 (calib.txt) and its first two ground-truth poses.
  Eigen::Matrix4d Tr = Eigen::Matrix4d::Identity();
  Tr.topRows<3>() << 4.276802385584e-04, -9.999672484946e-01, -8.084491683471e-03, -1.198459927713e-02,
      -7.210626507497e-03, 8.081198471645e-03, -9.999413164504e-01, -5.403984729748e-02, 9.999738645903e-01,
      4.859485810390e-04, -7.206933692422e-03, -2.921968648686e-01;
  Eigen::Matrix4d P1 = Eigen::Matrix4d::Identity();
  P1.topRows<3>() << 9.999978e-01, 5.272628e-04, -2.066935e-03, -4.690294e-02, -5.296506e-04, 9.999992e-01,
      -1.154865e-03, -2.839928e-02, 2.066324e-03, 1.155958e-03, 9.999971e-01, 8.586941e-01;
  const Trajectory lidar = camera_to_lidar_poses({Eigen::Matrix4d::Identity(), P1}, Tr);
  EXPECT_TRUE(lidar[0].isApprox(Eigen::Matrix4d::Identity(), 1e-12));
  // The camera's forward z is the LiDAR's forward x: 0.86 m ahead, little sideways or up.
  EXPECT_NEAR(lidar[1](0, 3), 0.86, 0.01);
  EXPECT_LT(std::abs(lidar[1](1, 3)), 0.06);
  EXPECT_LT(std::abs(lidar[1](2, 3)), 0.03);
}

}  // namespace
}  // namespace glidr::odometry
