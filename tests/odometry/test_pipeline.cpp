// The pipeline: a simulated drive, the real KITTI frames (dense and 16 beams), bad options.
#include "data/projection.hpp"
#include "odometry/pipeline.hpp"
#include "odometry/se3.hpp"
#include "odometry/trajectory_metrics.hpp"
#include "scene.hpp"
#include "test_util.hpp"

namespace glidr::odometry {
namespace {

using namespace test;

/// T_world_lidar relative to the first frame, the odometry's world.
Trajectory relative_to_first(const Trajectory& poses) {
  Trajectory out;
  for (const auto& T : poses) out.push_back(se3_inverse(poses.front()) * T);
  return out;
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
  std::printf("[ simulated drive: ATE %.4f m, RPE %.4f m / %.4f deg, sigma %.3f m ]\n", ate.rmse_m, rpe.trans_rmse_m,
              rpe.rot_rmse_deg, odometry.sigma());
}

TEST(Pipeline, AFrameWithNoPointIsCountedAndPlacedAtItsConstantVelocityGuess) {
  // Frame 20 given no point, frame 21 only points inside min_range (5 m): both empty after the
  // range filter. Each lands exactly at its guess (the last motion again), and the drive is still
  // tracked after them.
  const Scene scene;
  const Trajectory truth = drive(40);
  std::mt19937 rng(2);
  OdometryPipeline odometry;
  const Points3d near = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -2, 0.5), Eigen::Vector3d(-3, 3, 0)};
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (i == 20) {
      odometry.register_frame(Points3d{});
    } else if (i == 21) {
      odometry.register_frame(near);
    } else {
      odometry.register_frame(scene.scan(truth[i], rng));
    }
  }
  EXPECT_EQ(odometry.empty_frames(), 2u);
  const auto& poses = odometry.poses();
  for (std::size_t i : {20, 21}) {
    const Eigen::Matrix4d guess = poses[i - 1] * se3_inverse(poses[i - 2]) * poses[i - 1];
    EXPECT_LT((poses[i] - guess).norm(), 1e-9) << "frame " << i;
  }
  const auto ate = absolute_trajectory_error(odometry.poses(), relative_to_first(truth));
  EXPECT_LT(ate.rmse_m, 0.15);
  std::printf("[ two empty frames: ATE %.4f m ]\n", ate.rmse_m);
}

// ---- Guarded by a mask ------------------------------------------------------------------------

/// The hall's sweep with traffic that moves with the sensor: boxes fixed in the sensor frame (a
/// lorry along each side, a van ahead), ray-cast with the hall, the nearest surface winning;
/// `moving` marks the points on them (the oracle mask).
Scan scan_in_traffic(const Scene& scene, const Eigen::Matrix4d& T_world_lidar, std::mt19937& rng,
                     std::vector<bool>& moving) {
  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> traffic = {
      {{-6, -5.5, -1.6}, {6, -3, 1.6}}, {{-5, 3, -1.6}, {7, 5.5, 1.6}}, {{6, -1.2, -1.6}, {11, 1.2, 1.0}}};
  const auto box_range = [&](const Eigen::Vector3d& d) {
    double best = 1e9;
    for (const auto& [lo, hi] : traffic) {
      double t0 = 0.0, t1 = 1e9;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) {
          if (0.0 < lo[a] || 0.0 > hi[a]) t0 = 1e9;
          continue;
        }
        const double ta = lo[a] / d[a], tb = hi[a] / d[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
      }
      if (t0 < t1 && t0 > 0.0) best = std::min(best, t0);
    }
    return best;
  };
  std::normal_distribution<double> noise(0.0, 0.01);
  const Eigen::Matrix3d R = T_world_lidar.topLeftCorner<3, 3>();
  const Eigen::Vector3d o = T_world_lidar.topRightCorner<3, 1>();
  Scan points;
  moving.clear();
  for (int beam = 0; beam < 64; beam += 2) {
    const double elevation = (2.0 - 26.8 * beam / 63.0) * kDeg;
    for (int col = 0; col < 1024; col += 2) {
      const double azimuth = test::kPi - 2.0 * test::kPi * col / 1024.0;
      const Eigen::Vector3d d(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                              std::sin(elevation));
      const double hall = scene.cast(o, R * d), box = box_range(d), range = std::min(hall, box);
      if (range > 100.0) continue;
      const Eigen::Vector3d p = (range + noise(rng)) * d;
      points.push_back({float(p.x()), float(p.y()), float(p.z()), 0.5f});
      moving.push_back(box < hall);
    }
  }
  return points;
}

TEST(Pipeline, GuardedByAnExactMaskItIsTheRawRegistrationWhereNothingMoves) {
  // Every point static: the masked registration is the raw one, never overrules, and the poses
  // are those of the unguarded pipeline, bit for bit.
  const Scene scene;
  const Trajectory truth = drive(20);
  std::mt19937 rng(3);
  OdometryPipeline plain, guarded;
  for (const auto& T : truth) {
    const Points3d points = to_points(scene.scan(T, rng));
    plain.register_frame(points);
    EXPECT_FALSE(guarded.register_frame(points, points).overruled);
  }
  EXPECT_EQ(guarded.overruled_frames(), 0u);
  for (std::size_t i = 0; i < truth.size(); ++i) EXPECT_EQ(plain.poses()[i], guarded.poses()[i]) << "frame " << i;
}

/// The drive through the hall from rest: its speed ramps up to 0.6 m a frame over 15 frames (4 m/s^2).
Trajectory drive_from_rest(int frames) {
  Trajectory poses;
  Eigen::Vector3d position(-15, -3, 1.73);
  for (int i = 0; i < frames; ++i) {
    const double heading = 0.25 * std::sin(i / 8.0);
    poses.push_back(pose(rot(heading, {0, 0, 1}), position));
    position += 0.6 * std::min(1.0, (i + 1) / 15.0) * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
  }
  return poses;
}

TEST(Pipeline, GuardedByTheMaskItTracksTheHallThroughTrafficThatMovesWithIt) {
  const Scene scene;
  const Trajectory truth = drive_from_rest(40);
  const Trajectory gt = relative_to_first(truth);
  std::mt19937 rng(5);
  OdometryPipeline plain, masked, guarded, confirmed;
  std::size_t points_total = 0, points_moving = 0, confirmed_points = 0;
  for (const auto& T : truth) {
    std::vector<bool> moving;
    const Scan scan = scan_in_traffic(scene, T, rng, moving);
    Points3d all, still, movers;
    for (std::size_t p = 0; p < scan.size(); ++p) {
      all.emplace_back(scan[p].x, scan[p].y, scan[p].z);
      (moving[p] ? movers : still).push_back(all.back());
      points_total += 1;
      points_moving += moving[p];
    }
    plain.register_frame(all);
    masked.register_frame(still);
    guarded.register_frame(all, still);
    const bool first = confirmed.poses().empty();
    const std::size_t taken = confirmed.register_confirmed(still, movers).confirmed_points;
    if (!first) confirmed_points += taken;
  }
  const double share = double(points_moving) / double(points_total);
  const double ate_plain = absolute_trajectory_error(plain.poses(), gt).rmse_m,
               ate_masked = absolute_trajectory_error(masked.poses(), gt).rmse_m,
               ate_guarded = absolute_trajectory_error(guarded.poses(), gt).rmse_m,
               ate_confirmed = absolute_trajectory_error(confirmed.poses(), gt).rmse_m;
  std::printf(
      "[ traffic %.0f %% of the points: ATE raw %.3f m, masked %.3f m, guarded %.3f m (%zu frames overruled), "
      "confirmed %.3f m (%zu traffic points confirmed after the first frame) ]\n",
      100 * share, ate_plain, ate_masked, ate_guarded, guarded.overruled_frames(), ate_confirmed, confirmed_points);
  // From rest the map cannot tell traffic that starts with the car from a parked car: it lands
  // where the first frames put it, is confirmed, and holds the registration back nearly as much
  // as it holds the raw scans' (the busy towns, which start in motion, are experiments/guarded's).
  EXPECT_GT(confirmed_points, 1000u);
  EXPECT_LT(ate_confirmed, ate_plain);
  EXPECT_GT(ate_confirmed, ate_masked);
  EXPECT_GT(share, 0.2);
  EXPECT_GT(ate_plain, 1.0);  // the traffic holds the raw registration back
  EXPECT_LT(ate_masked, 0.7 * ate_plain);
  // The masked points' registration where it travels farther, as far as the car accelerates, and
  // where the hall's points fit it better.
  EXPECT_GT(guarded.overruled_frames(), 3u);
  EXPECT_LT(ate_guarded, 0.95 * ate_plain);
}

TEST(Pipeline, ConfirmedByTheMapAWrongMaskCostsNothingWhereNothingMoves) {
  // Nothing moves, but the mask calls every point beyond 12 m dynamic (parked cars, facades): the
  // masked points alone track the hall less well; the map confirms the others, and the confirmed
  // registration is the raw scans' to within a centimetre.
  const Scene scene;
  const Trajectory truth = drive_from_rest(40);
  const Trajectory gt = relative_to_first(truth);
  std::mt19937 rng(6);
  OdometryPipeline plain, confirmed;
  std::size_t dynamic_source = 0, confirmed_points = 0;
  for (const auto& T : truth) {
    const Points3d all = to_points(scene.scan(T, rng));
    Points3d near, far;
    for (const auto& p : all) (p.norm() > 12.0 ? far : near).push_back(p);
    plain.register_frame(all);
    const bool first = confirmed.poses().empty();
    const FrameResult result = confirmed.register_confirmed(near, far);
    if (first) continue;
    dynamic_source += voxel_downsample(voxel_downsample(range_filter(far, 5.0, 100.0), 0.5), 1.5).size();
    confirmed_points += result.confirmed_points;
  }
  const double ate_plain = absolute_trajectory_error(plain.poses(), gt).rmse_m,
               ate_confirmed = absolute_trajectory_error(confirmed.poses(), gt).rmse_m;
  std::printf("[ a wrong mask: ATE raw %.4f m, confirmed %.4f m, %.1f %% of the far points confirmed ]\n", ate_plain,
              ate_confirmed, 100.0 * confirmed_points / dynamic_source);
  EXPECT_GT(confirmed_points, 0.8 * dynamic_source);
  EXPECT_LT(ate_confirmed, ate_plain + 0.01);
}

/// A frame in an endless straight corridor (a floor and two walls along x, 8 m to either side) in
/// traffic that moves with the sensor (a lorry along each side, a van ahead): sensor-frame points,
/// `moving` marking the traffic's. The corridor looks the same from every x, so its points leave
/// the motion along it unconstrained.
Points3d corridor_in_traffic(std::mt19937& rng, std::vector<bool>& moving) {
  std::uniform_real_distribution<double> along(-40, 40), across(-8, 8), up(-1.73, 3), u(0, 1);
  Points3d points;
  moving.clear();
  const auto add = [&](const Eigen::Vector3d& p, bool mover) {
    points.push_back(p);
    moving.push_back(mover);
  };
  for (int i = 0; i < 1500; ++i) add({along(rng), across(rng), -1.73}, false);
  for (int i = 0; i < 1000; ++i) add({along(rng), u(rng) < 0.5 ? -8.0 : 8.0, up(rng)}, false);
  for (int i = 0; i < 600; ++i) add({-6 + 12 * u(rng), -3.0, -1.6 + 3.2 * u(rng)}, true);
  for (int i = 0; i < 600; ++i) add({-5 + 12 * u(rng), 3.0, -1.6 + 3.2 * u(rng)}, true);
  for (int i = 0; i < 300; ++i) add({6.0, -1.2 + 2.4 * u(rng), -1.6 + 2.6 * u(rng)}, true);
  return points;
}

TEST(Pipeline, GuardedItDoesNotTakeAStaticRegistrationThatTheStaticPointsDoNotConstrain) {
  // Without the constraint test the guard takes the masked registration where it slides farther
  // along the corridor; with it, the corridor's floor and walls do not pin the motion along it,
  // and the raw registration stays, bit for bit.
  OdometryOptions unchecked;
  unchecked.guard_min_constraint = 0.0;
  OdometryPipeline plain, guarded, guarded_unchecked(unchecked);
  std::mt19937 rng(7);
  for (int frame = 0; frame < 60; ++frame) {
    std::vector<bool> moving;
    const Points3d all = corridor_in_traffic(rng, moving);
    Points3d still;
    for (std::size_t p = 0; p < all.size(); ++p)
      if (!moving[p]) still.push_back(all[p]);
    plain.register_frame(all);
    guarded.register_frame(all, still);
    guarded_unchecked.register_frame(all, still);
  }
  std::printf(
      "[ corridor: the guard without its constraint test overruled %zu of 60 frames, ending %.2f m from the start ]\n",
      guarded_unchecked.overruled_frames(), guarded_unchecked.poses().back().topRightCorner<3, 1>().norm());
  EXPECT_GT(guarded_unchecked.overruled_frames(), 0u);
  EXPECT_EQ(guarded.overruled_frames(), 0u);
  for (std::size_t i = 0; i < plain.poses().size(); ++i) EXPECT_EQ(plain.poses()[i], guarded.poses()[i]) << i;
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
  for (std::size_t i = 1; i < scans.size(); ++i)
    deltas.push_back(se3_inverse(odometry.poses()[i - 1]) * odometry.poses()[i]);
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
  config = {};
  config.guard_min_constraint = 1.5;
  EXPECT_ERROR_MENTIONS(OdometryPipeline{config}, "guard_min_constraint");
  config = {};
  config.confirm_sigmas = -1.0;
  EXPECT_ERROR_MENTIONS(OdometryPipeline{config}, "confirm_sigmas");
}

}  // namespace
}  // namespace glidr::odometry
