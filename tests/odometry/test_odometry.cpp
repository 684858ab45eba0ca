// The odometry module: SE(3), the voxel map, preprocessing, the adaptive threshold, trajectory
// metrics against hand-computed oracles, ICP on an analytically ray-cast scene, the real KITTI
// frames, and `glidr odometry` driven as a user would.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <tuple>

#include "core/error.hpp"
#include "data/kitti.hpp"
#include "data/projection.hpp"
#include "odometry/adaptive_threshold.hpp"
#include "odometry/pipeline.hpp"
#include "odometry/preprocessing.hpp"
#include "odometry/registration.hpp"
#include "odometry/se3.hpp"
#include "odometry/trajectory_metrics.hpp"
#include "odometry/trajectory_picture.hpp"
#include "odometry/voxel_hash_map.hpp"
#include "test_util.hpp"

namespace glidr::odometry {
namespace {

using test::TempDir;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Eigen::Matrix3d rot(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}
Eigen::Matrix4d pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = t;
  return T;
}
Eigen::Matrix4d translation(double x, double y = 0.0, double z = 0.0) {
  return pose(Eigen::Matrix3d::Identity(), {x, y, z});
}

// ---- SE(3) ------------------------------------------------------------------------------------

TEST(Se3, ExpLogRoundTripFromTinyToNearlyHalfTurnAngles) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (const double angle : {0.0, 1e-9, 1e-6, 1e-3, 0.1, 1.0, 2.0, 3.0, 3.1, kPi - 1e-4, kPi - 1e-7}) {
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3d axis = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      Vector6d xi;
      xi << normal(rng), normal(rng), normal(rng), angle * axis;
      const Eigen::Matrix4d T = se3_exp(xi);
      EXPECT_NEAR((T.topLeftCorner<3, 3>().transpose() * T.topLeftCorner<3, 3>() - Eigen::Matrix3d::Identity()).norm(),
                  0.0, 1e-12);
      const Vector6d back = se3_log(T);
      EXPECT_LT((back - xi).norm(), angle > 3.14 ? 1e-6 : 1e-9) << "angle " << angle << "\n" << back.transpose();
      EXPECT_LT((se3_exp(back) - T).norm(), 1e-10);
      EXPECT_NEAR(rotation_angle(T.topLeftCorner<3, 3>()), angle, 1e-9);
    }
  }
}

TEST(Se3, ExpMatchesAFiniteCompositionOfSmallSteps) {
  // exp(M) = lim (I + M/n)^n: 2^24 first-order steps, composed by squaring 24 times.
  Vector6d xi;
  xi << 0.7, -1.2, 0.4, 0.3, -0.9, 1.4;
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M.topLeftCorner<3, 3>() = hat(xi.tail<3>());
  M.topRightCorner<3, 1>() = xi.head<3>();
  Eigen::Matrix4d step = Eigen::Matrix4d::Identity() + M / double(1 << 24);
  for (int i = 0; i < 24; ++i) step = step * step;
  EXPECT_LT((se3_exp(xi) - step).norm(), 1e-6);
  EXPECT_TRUE(so3_exp(xi.tail<3>()).isApprox(rot(xi.tail<3>().norm(), xi.tail<3>()), 1e-12));
  // The group law: exp(a xi) exp(b xi) = exp((a + b) xi).
  EXPECT_LT((se3_exp(0.3 * xi) * se3_exp(0.7 * xi) - se3_exp(xi)).norm(), 1e-12);
}

TEST(Se3, InverseAndHat) {
  const Eigen::Matrix4d T = pose(rot(0.8, {1, 2, 3}), {4, -5, 6});
  EXPECT_TRUE((se3_inverse(T) * T).isApprox(Eigen::Matrix4d::Identity(), 1e-12));
  const Eigen::Vector3d v(1, 2, 3), w(-4, 0.5, 2);
  EXPECT_TRUE((hat(v) * w).isApprox(v.cross(w)));
}

// ---- Voxel map --------------------------------------------------------------------------------

TEST(VoxelTable, AgreesWithStdMapUnderRandomInsertsAndErases) {
  // Coordinates from a small range pack keys into long probe runs, which erase must keep intact.
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> coord(-6, 6), op(0, 2);
  VoxelTable table;
  std::map<std::tuple<int, int, int>, std::uint32_t> reference;
  for (std::uint32_t i = 0; i < 20000; ++i) {
    const Voxel v{coord(rng), coord(rng), coord(rng)};
    const auto key = std::make_tuple(v.x, v.y, v.z);
    if (op(rng) == 0) {
      table.erase(v);
      reference.erase(key);
    } else {
      const bool fresh = reference.emplace(key, i).second;
      EXPECT_EQ(table.emplace(v, i).second, fresh);
    }
    ASSERT_EQ(table.size(), reference.size());
  }
  for (int x = -6; x <= 6; ++x) {
    for (int y = -6; y <= 6; ++y) {
      for (int z = -6; z <= 6; ++z) {
        const auto it = reference.find({x, y, z});
        EXPECT_EQ(table.find({x, y, z}), it == reference.end() ? VoxelTable::kNone : it->second);
      }
    }
  }
}

TEST(VoxelHashMap, NearestIsTheBruteForceNearestOverTheNeighbouringVoxels) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  VoxelHashMap map(1.0, 20);
  Points3d cloud;
  for (int i = 0; i < 3000; ++i) cloud.emplace_back(u(rng), u(rng), u(rng));
  map.add_points(cloud);
  const Points3d stored = map.point_cloud();
  EXPECT_EQ(stored.size(), map.points());
  EXPECT_LT(stored.size(), cloud.size());  // 512 voxels of at most 20 points
  for (int q = 0; q < 300; ++q) {
    const Eigen::Vector3d query(u(rng), u(rng), u(rng));
    const Voxel c = voxel_of(query, 1.0);
    double best = 1e300;
    for (const auto& p : stored) {
      const Voxel v = voxel_of(p, 1.0);
      if (std::abs(v.x - c.x) <= 1 && std::abs(v.y - c.y) <= 1 && std::abs(v.z - c.z) <= 1)
        best = std::min(best, (p - query).squaredNorm());
    }
    Eigen::Vector3d nearest;
    double d2 = 0.0;
    ASSERT_TRUE(map.nearest(query, nearest, d2));
    EXPECT_NEAR(d2, best, 1e-5);
  }
  Eigen::Vector3d nearest;
  double d2 = 0.0;
  EXPECT_FALSE(map.nearest({50.0, 0.0, 0.0}, nearest, d2));
}

TEST(VoxelHashMap, CapsPointsPerVoxelAndKeepsThemApart) {
  VoxelHashMap map(1.0, 5);  // spacing sqrt(1/5) = 0.447 m
  map.add_points({{0.1, 0.1, 0.1}, {0.2, 0.1, 0.1}, {0.9, 0.1, 0.1}, {0.1, 0.9, 0.1}, {0.9, 0.9, 0.1},
                  {0.1, 0.1, 0.9}, {0.9, 0.9, 0.9}, {0.5, 0.5, 0.5}});
  EXPECT_EQ(map.voxels(), 1u);
  // (0.2, 0.1, 0.1) is 0.1 m from the first point; the 7th and 8th find the voxel full.
  EXPECT_EQ(map.points(), 5u);
  const Points3d p = map.point_cloud();
  EXPECT_NEAR(p[1].x(), 0.9, 1e-6);
}

TEST(VoxelHashMap, RemovesFarVoxelsAndStaysConsistent) {
  VoxelHashMap map(1.0, 20);
  Points3d line;
  for (int i = -50; i <= 50; ++i) line.emplace_back(i + 0.5, 0.5, 0.5);
  map.add_points(line);
  EXPECT_EQ(map.voxels(), 101u);
  map.remove_far_from({10.0, 0.0, 0.0}, 20.0);
  EXPECT_EQ(map.voxels(), 40u);  // x = -9.5 ... 29.5: the points within 20 m
  Eigen::Vector3d nearest;
  double d2 = 0.0;
  for (int i = -50; i <= 50; ++i) {
    const bool kept = (Eigen::Vector3d(i + 0.5, 0.5, 0.5) - Eigen::Vector3d(10, 0, 0)).norm() <= 20.0;
    ASSERT_EQ(map.nearest({i + 0.5, 0.5, 0.5}, nearest, d2) && d2 < 1e-9, kept) << i;
  }
}

// ---- Preprocessing ----------------------------------------------------------------------------

TEST(Preprocessing, RangeFilterAndFirstPointPerVoxel) {
  const Points3d points = {{0.5, 0, 0}, {3, 0, 0}, {0, 120, 0}, {3.2, 0.1, 0}, {-3, 0, 0}, {0, 0, 99}};
  const Points3d kept = range_filter(points, 1.0, 100.0);
  ASSERT_EQ(kept.size(), 4u);
  EXPECT_EQ(kept[0], points[1]);
  const Points3d down = voxel_downsample(kept, 1.0);
  ASSERT_EQ(down.size(), 3u);  // (3.2, 0.1) shares the voxel of (3, 0) and comes later
  EXPECT_EQ(down[0], points[1]);
  EXPECT_EQ(down[1], points[4]);
  Scan scan = {{1, 2, 3, 0}, {NAN, 0, 0, 0}, {0, INFINITY, 0, 0}};
  EXPECT_EQ(to_points(scan).size(), 1u);
}

TEST(Preprocessing, AzimuthTimesAndConstantVelocityDeskew) {
  const Points3d points = {{-1, 1e-9, 0}, {0, 1, 0}, {1, 0, 0}, {0, -1, 0}};
  const auto t = azimuth_timestamps(points);
  EXPECT_NEAR(t[0], 0.0, 1e-6);  // starts behind, turns clockwise: left, front, right
  EXPECT_NEAR(t[1], 0.25, 1e-12);
  EXPECT_NEAR(t[2], 0.5, 1e-12);
  EXPECT_NEAR(t[3], 0.75, 1e-12);
  const Points3d same = deskew(points, t, Eigen::Matrix4d::Identity());
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_LT((same[i] - points[i]).norm(), 1e-12);
  // Moving 1 m forward a sweep: a point taken at time t moves by (t - 0.5) m along x.
  const Points3d moved = deskew(points, t, translation(1.0));
  for (std::size_t i = 0; i < points.size(); ++i)
    EXPECT_LT((moved[i] - points[i] - Eigen::Vector3d(t[i] - 0.5, 0, 0)).norm(), 1e-9);
}

TEST(AdaptiveThreshold, StartsAtTheInitialValueAndLearnsFromRealMotion) {
  AdaptiveThreshold threshold(2.0, 0.1, 100.0);
  EXPECT_DOUBLE_EQ(threshold.sigma(), 2.0);
  threshold.update(translation(0.05));  // below min_motion_th: not a sample
  EXPECT_DOUBLE_EQ(threshold.sigma(), 2.0);
  threshold.update(translation(1.0));
  EXPECT_DOUBLE_EQ(threshold.sigma(), std::sqrt((4.0 + 1.0) / 2.0));
  // 0.01 rad at 100 m moves a point 2 * 100 * sin(0.005) = 1.0 m.
  EXPECT_NEAR(AdaptiveThreshold::model_error(pose(rot(0.01, {0, 0, 1}), {0, 0, 0}), 100.0), 200.0 * std::sin(0.005),
              1e-12);
}

// ---- Trajectory metrics -----------------------------------------------------------------------

Trajectory wavy_trajectory(int frames) {
  Trajectory poses;
  for (int i = 0; i < frames; ++i)
    poses.push_back(pose(rot(0.02 * i, {0.1, 0.2, 1.0}), {1.0 * i, 3.0 * std::sin(0.1 * i), 0.1 * i}));
  return poses;
}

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

TEST(TrajectoryMetrics, AteIgnoresARigidTransformOfTheEstimate) {
  const Trajectory truth = wavy_trajectory(100);
  Trajectory noisy = truth;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (auto& T : noisy) T.topRightCorner<3, 1>() += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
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

TEST(TrajectoryPicture, DrawsBothTrajectoriesAndTheStart) {
  const Trajectory truth = wavy_trajectory(50);
  Trajectory estimate = truth;
  for (auto& T : estimate) T(1, 3) += 2.0;
  const auto image = trajectory_picture(estimate, &truth, 200);
  ASSERT_EQ(image.width, 200);
  int grey = 0, coloured = 0, black = 0;
  for (const auto& p : image.pixels) {
    grey += p == data::Rgb{150, 150, 150};
    black += p == data::Rgb{0, 0, 0};
    coloured += p[0] != p[1] || p[1] != p[2];
  }
  EXPECT_GT(grey, 50);
  EXPECT_GT(coloured, 50);
  EXPECT_EQ(black, 81);
}

// ---- ICP on a ray-cast scene ------------------------------------------------------------------

/// A parking hall, ray-cast exactly: a closed box room, a grid of columns, crates and parked cars.
/// Point-to-point ICP against a sparse voxel map of big planes (floor, walls) is biased by the
/// scan pattern by a few centimetres a frame; the columns and boxes are what pin the motion down,
/// as the clutter of a real street does.
struct Scene {
  Eigen::Vector3d room_min{-30, -20, 0}, room_max{30, 20, 8};
  std::vector<Eigen::Vector3d> pillars = [] {  // x, y, radius
    std::vector<Eigen::Vector3d> p;
    for (int i = 0; i < 8; ++i) {
      for (const double y : {-16.0, -9.0, 6.0, 13.0}) p.emplace_back(-28.0 + 8.0 * i + 0.7 * (i % 3), y, 0.3 + 0.05 * (i % 4));
    }
    return p;
  }();
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> crates = {  // min and max corners
      {{-14, -15, 0}, {-11, -12, 1.5}},     {{5, 12, 0}, {7, 16, 2.5}},        {{14, -16, 0}, {20, -13, 1.0}},
      {{-22, 7, 0}, {-17.5, 8.8, 1.5}},     {{-7, 7.5, 0}, {-2.5, 9.3, 1.4}},  {{9, 7, 0}, {13.5, 8.8, 1.6}},
      {{-18, -12, 0}, {-13.5, -10.2, 1.5}}, {{0, -12.5, 0}, {4.5, -10.7, 1.4}}, {{17, -12, 0}, {21.5, -10.2, 1.5}}};

  /// Distance along the unit ray o + t d to the first surface.
  double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double best = 1e9;
    for (int a = 0; a < 3; ++a) {  // the room from inside
      if (d[a] > 1e-12) best = std::min(best, (room_max[a] - o[a]) / d[a]);
      if (d[a] < -1e-12) best = std::min(best, (room_min[a] - o[a]) / d[a]);
    }
    for (const auto& c : pillars) {  // vertical cylinders
      const double dx = o.x() - c.x(), dy = o.y() - c.y();
      const double A = d.x() * d.x() + d.y() * d.y(), B = dx * d.x() + dy * d.y(), C = dx * dx + dy * dy - c.z() * c.z();
      const double disc = B * B - A * C;
      if (A > 1e-12 && disc >= 0.0) {
        const double t = (-B - std::sqrt(disc)) / A;
        if (t > 0.0) best = std::min(best, t);
      }
    }
    for (const auto& [lo, hi] : crates) {  // slab test
      double t0 = 0.0, t1 = 1e9;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) {
          if (o[a] < lo[a] || o[a] > hi[a]) t0 = 1e9;
          continue;
        }
        const double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
      }
      if (t0 < t1 && t0 > 0.0) best = std::min(best, t0);
    }
    return best;
  }

  /// A 64-beam x 1024-column sweep (+2 to -24.8 deg) from T_world_lidar, 1 cm range noise.
  Scan scan(const Eigen::Matrix4d& T_world_lidar, std::mt19937& rng) const {
    std::normal_distribution<double> noise(0.0, 0.01);
    const Eigen::Matrix3d R = T_world_lidar.topLeftCorner<3, 3>();
    const Eigen::Vector3d o = T_world_lidar.topRightCorner<3, 1>();
    Scan points;
    for (int beam = 0; beam < 64; ++beam) {
      const double elevation = (2.0 - 26.8 * beam / 63.0) * kDeg;
      for (int col = 0; col < 1024; ++col) {
        const double azimuth = kPi - 2.0 * kPi * col / 1024.0;
        const Eigen::Vector3d d(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                                std::sin(elevation));
        const double range = cast(o, R * d);
        if (range > 100.0) continue;
        const Eigen::Vector3d p = (range + noise(rng)) * d;
        points.push_back({float(p.x()), float(p.y()), float(p.z()), 0.5f});
      }
    }
    return points;
  }
};

/// A drive through the room: 0.6 m a frame, weaving, with small roll, pitch and bounce.
Trajectory drive(int frames) {
  Trajectory poses;
  Eigen::Vector3d position(-15, -3, 1.73);
  double heading = 0.0;
  for (int i = 0; i < frames; ++i) {
    heading = 0.25 * std::sin(i / 8.0);
    const Eigen::Matrix3d R = rot(heading, {0, 0, 1}) * rot(0.01 * std::sin(i / 5.0), {0, 1, 0}) *
                              rot(0.01 * std::cos(i / 6.0), {1, 0, 0});
    poses.push_back(pose(R, position + Eigen::Vector3d(0, 0, 0.05 * std::sin(i / 4.0))));
    position += 0.6 * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
  }
  return poses;
}

/// T_world_lidar relative to the first frame, the odometry's world.
Trajectory relative_to_first(const Trajectory& poses) {
  Trajectory out;
  for (const auto& T : poses) out.push_back(se3_inverse(poses.front()) * T);
  return out;
}

TEST(Registration, RecoversAKnownMotionBetweenTwoSweeps) {
  const Scene scene;
  std::mt19937 rng(1);
  const Eigen::Matrix4d A = translation(-15, -3, 1.73);
  const Eigen::Matrix4d B = A * pose(rot(2 * kDeg, {0.1, 0.1, 1}), {0.8, 0.2, 0.05});
  VoxelHashMap map(1.0, 20);
  map.add_points(voxel_downsample(to_points(scene.scan(A, rng)), 0.5));
  const Points3d source = voxel_downsample(voxel_downsample(to_points(scene.scan(B, rng)), 0.5), 1.5);
  const auto result = align_points_to_map(source, map, Eigen::Matrix4d::Identity(), 6.0, 2.0);
  EXPECT_TRUE(result.converged);
  EXPECT_GT(result.correspondences, source.size() / 2);
  const Eigen::Matrix4d truth = se3_inverse(A) * B;
  const Eigen::Matrix4d error = se3_inverse(truth) * result.T_world_lidar;
  // One sweep as the map: the scan pattern on floor and walls biases point-to-point ICP a little.
  EXPECT_LT((error.topRightCorner<3, 1>().norm()), 0.05);
  EXPECT_LT(rotation_angle(error.topLeftCorner<3, 3>()), 0.3 * kDeg);
  // Nothing to register against: the guess comes back.
  const auto none = align_points_to_map(source, VoxelHashMap(1.0, 20), B, 6.0, 2.0);
  EXPECT_EQ(none.T_world_lidar, B);
  EXPECT_EQ(none.iterations, 0);
}

TEST(Pipeline, TracksASimulatedDriveWithinFiveCentimetres) {
  const Scene scene;
  const Trajectory truth = drive(50);
  std::mt19937 rng(2);
  OdometryPipeline odometry;
  for (const auto& T : truth) odometry.register_frame(scene.scan(T, rng));
  const Trajectory gt = relative_to_first(truth);
  const auto ate = absolute_trajectory_error(odometry.poses(), gt);
  const auto rpe = relative_pose_error(odometry.poses(), gt);
  EXPECT_LT(ate.rmse_m, 0.05);
  EXPECT_LT(rpe.trans_rmse_m, 0.03);
  EXPECT_LT(rpe.rot_rmse_deg, 0.2);
  EXPECT_LT(odometry.sigma(), 2.0);  // learned from the motion
  std::printf("[ simulated drive: ATE %.4f m, RPE %.4f m / %.4f deg, sigma %.3f m ]\n", ate.rmse_m,
              rpe.trans_rmse_m, rpe.rot_rmse_deg, odometry.sigma());
}

// ---- The real KITTI frames --------------------------------------------------------------------

/// The three real KITTI 00 scans, optionally thinned to every `beam_stride`-th beam through the
/// projection (64 -> 16 beams at stride 4).
std::vector<Scan> kitti_scans(int beam_stride) {
  data::ImageOptions sparse;
  sparse.beam_stride = beam_stride;
  std::vector<Scan> scans;
  for (int i = 0; i < 3; ++i) {
    const auto scan = data::read_bin(test::kitti_sample() / "velodyne" / ("00000" + std::to_string(i) + ".bin"));
    scans.push_back(data::sparse_scan(scan, sparse));
  }
  return scans;
}

/// The per-frame motions T_prev_cur the pipeline estimates over the scans.
std::vector<Eigen::Matrix4d> motions(const std::vector<Scan>& scans) {
  OdometryPipeline odometry;
  for (const auto& scan : scans) odometry.register_frame(scan);
  std::vector<Eigen::Matrix4d> deltas;
  for (std::size_t i = 1; i < scans.size(); ++i) deltas.push_back(se3_inverse(odometry.poses()[i - 1]) * odometry.poses()[i]);
  return deltas;
}

/// An oracle that shares nothing with ICP: the pure forward offset x (0.4 to 1.0 m, 2.5 cm steps)
/// that puts the most points of scan `b` within 5 cm of scan `a` at almost full resolution. It ignores
/// the small turn and sideways motion, so it agrees with ICP to a few centimetres only.
double best_forward_offset(const Scan& a, const Scan& b) {
  VoxelHashMap dense(0.1, 20);  // reaches 10 cm or more around a query; keeps points 2.2 cm apart
  dense.add_points(range_filter(to_points(a), 3.0, 100.0));
  const Points3d source = voxel_downsample(range_filter(to_points(b), 3.0, 100.0), 0.5);
  double best_x = 0.0;
  int best_count = -1;
  for (double x = 0.4; x <= 1.0; x += 0.025) {
    int count = 0;
    for (const auto& p : source) {
      Eigen::Vector3d q;
      double d2 = 0.0;
      count += dense.nearest(p + Eigen::Vector3d(x, 0, 0), q, d2) && d2 < 0.05 * 0.05;
    }
    if (count > best_count) std::tie(best_x, best_count) = std::make_tuple(x, count);
  }
  return best_x;
}

void expect_forward_motion(const std::vector<Eigen::Matrix4d>& deltas, double min_forward, double max_forward) {
  for (const auto& T : deltas) {
    EXPECT_GT(T(0, 3), min_forward) << T;
    EXPECT_LT(T(0, 3), max_forward) << T;
    EXPECT_LT(std::hypot(T(1, 3), T(2, 3)), 0.05) << T;
    EXPECT_LT(rotation_angle(T.topLeftCorner<3, 3>()), 0.5 * kDeg) << T;
  }
}

// KITTI's camera ground truth for frames 0-2 of sequence 00 says 0.859 m and 0.858 m a frame, but
// these three scans themselves align at about 0.70 m a frame: ICP with dense maps, the brute-force
// overlap oracle above (0.65 m) and the registration of frame 0 to frame 2 directly (1.45 m) all
// agree, and so do ICP and the oracle on the points above the ground only (z > -1.3, -0.5 or
// +0.5 m: 0.69-0.70 m and 0.65-0.68 m) and ICP after KISS-ICP's KITTI vertical-angle correction
// (0.205 deg, 0.70 m). The tests pin the scans' own motion and check it against the oracle.
TEST(Pipeline, RealKittiFramesMoveForwardAsTheScansThemselvesAlign) {
  const auto scans = kitti_scans(1);
  const auto deltas = motions(scans);
  expect_forward_motion(deltas, 0.62, 0.78);
  EXPECT_NEAR(deltas[0](0, 3), best_forward_offset(scans[0], scans[1]), 0.07);
  EXPECT_NEAR(deltas[1](0, 3), best_forward_offset(scans[1], scans[2]), 0.07);
}

TEST(Pipeline, RealKittiFramesSparsifiedTo16Beams) {
  // With one 16-beam scan as the map, the first registration is pulled toward the scan pattern
  // (0.53 m); the second, against two scans, is back to 0.67 m.
  expect_forward_motion(motions(kitti_scans(4)), 0.45, 0.80);
}

TEST(Pipeline, RejectsABadConfig) {
  OdometryOptions config;
  config.min_range = 200.0;
  EXPECT_ERROR_MENTIONS(OdometryPipeline{config}, "min_range");
  config = {};
  config.voxel_size = 0.0;
  EXPECT_ERROR_MENTIONS(OdometryPipeline{config}, "voxel_size");
}

// ---- glidr odometry ---------------------------------------------------------------------------

using Run = test::GlidrRun;

Run glidr(const std::string& args, const TempDir& dir) { return test::run_glidr(args, dir); }

/// A sequence folder of the simulated drive: scans, poses.txt (T_world_lidar), identity calib.
std::filesystem::path write_drive(const TempDir& dir, int frames) {
  const auto seq = dir / "seq";
  std::filesystem::create_directories(seq / "velodyne");
  const Scene scene;
  const Trajectory truth = drive(frames);
  std::mt19937 rng(4);
  for (int i = 0; i < frames; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.bin", i);
    data::write_bin(seq / "velodyne" / name, scene.scan(truth[std::size_t(i)], rng));
  }
  data::write_poses(seq / "poses.txt", truth);
  data::write_calib(seq / "calib.txt", data::Calibration{});
  return seq;
}

TEST(Cli, OdometryReportsRateAndErrorsAgainstTheSequencePoses) {
  TempDir dir;
  const auto seq = write_drive(dir, 12);
  const auto run = glidr("odometry --in " + seq.string() + " --out " + (dir / "est.txt").string() + " --png " +
                             (dir / "traj.png").string() + " --json",
                         dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto report = nlohmann::json::parse(run.out);
  EXPECT_EQ(report["frames"], 12);
  EXPECT_GT(report["hz"].get<double>(), 0.0);
  EXPECT_LT(report["ate_m"].get<double>(), 0.05);
  EXPECT_LT(report["rpe_trans_m"].get<double>(), 0.05);
  EXPECT_LT(report["rpe_rot_deg"].get<double>(), 0.5);
  EXPECT_TRUE(report.contains("kitti_t_err_pct"));  // null: a 7 m drive has no 100 m segment
  EXPECT_EQ(data::read_poses(dir / "est.txt").size(), 12u);
  EXPECT_GT(std::filesystem::file_size(dir / "traj.png"), 100u);
  EXPECT_NE(run.err.find("12/12 frames"), std::string::npos) << run.err;
}

TEST(Cli, OdometryOfTheRealFramesWithoutGroundTruth) {
  TempDir dir;
  const auto run = glidr("odometry --in " + test::kitti_sample().string() + " --beam-stride 4 --json", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto report = nlohmann::json::parse(run.out);
  EXPECT_EQ(report["frames"], 3);
  EXPECT_FALSE(report.contains("ate_m"));
}

TEST(Cli, OdometryFailuresNameTheFile) {
  TempDir dir;
  auto run = glidr("odometry --in " + (dir / "nowhere").string(), dir);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find("nowhere"), std::string::npos) << run.err;
  const auto seq = write_drive(dir, 3);
  data::write_poses(dir / "short.txt", drive(2));
  run = glidr("odometry --in " + seq.string() + " --gt " + (dir / "short.txt").string(), dir);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("short.txt: 2 poses for 3 scans"), std::string::npos) << run.err;
  run = glidr("odometry --in " + seq.string() + " --source nothing", dir);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("nothing"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace glidr::odometry
