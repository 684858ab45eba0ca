#pragma once
// The odometry tests' world: pose helpers, a parking hall ray-cast exactly (its scans are the
// oracle of ICP), a drive through it, and that drive written as a sequence folder.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <vector>

#include "data/kitti.hpp"
#include "test_util.hpp"

namespace glidr::test {

using Trajectory = std::vector<Eigen::Matrix4d>;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;

inline Eigen::Matrix3d rot(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}
inline Eigen::Matrix4d pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = t;
  return T;
}
inline Eigen::Matrix4d translation(double x, double y = 0.0, double z = 0.0) {
  return pose(Eigen::Matrix3d::Identity(), {x, y, z});
}

/// A parking hall, ray-cast exactly: a closed box room, a grid of columns, crates and parked cars.
/// Point-to-point ICP against a sparse voxel map of big planes (floor, walls) is biased by the
/// scan pattern by a few centimetres a frame; the columns and boxes are what pin the motion down,
/// as the clutter of a real street does.
struct Scene {
  Eigen::Vector3d room_min{-30, -20, 0}, room_max{30, 20, 8};
  std::vector<Eigen::Vector3d> pillars = [] {  // x, y, radius
    std::vector<Eigen::Vector3d> p;
    for (int i = 0; i < 8; ++i) {
      for (const double y : {-16.0, -9.0, 6.0, 13.0})
        p.emplace_back(-28.0 + 8.0 * i + 0.7 * (i % 3), y, 0.3 + 0.05 * (i % 4));
    }
    return p;
  }();
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> crates = {  // min and max corners
      {{-14, -15, 0}, {-11, -12, 1.5}},     {{5, 12, 0}, {7, 16, 2.5}},         {{14, -16, 0}, {20, -13, 1.0}},
      {{-22, 7, 0}, {-17.5, 8.8, 1.5}},     {{-7, 7.5, 0}, {-2.5, 9.3, 1.4}},   {{9, 7, 0}, {13.5, 8.8, 1.6}},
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
      const double A = d.x() * d.x() + d.y() * d.y(), B = dx * d.x() + dy * d.y(),
                   C = dx * dx + dy * dy - c.z() * c.z();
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

/// 300 m of gently curving, climbing motion with a slow turn: a trajectory to score.
inline Trajectory wavy_trajectory(int frames) {
  Trajectory poses;
  for (int i = 0; i < frames; ++i)
    poses.push_back(pose(rot(0.02 * i, {0.1, 0.2, 1.0}), {1.0 * i, 3.0 * std::sin(0.1 * i), 0.1 * i}));
  return poses;
}

/// A drive through the room: 0.6 m a frame, weaving, with small roll, pitch and bounce.
inline Trajectory drive(int frames) {
  Trajectory poses;
  Eigen::Vector3d position(-15, -3, 1.73);
  double heading = 0.0;
  for (int i = 0; i < frames; ++i) {
    heading = 0.25 * std::sin(i / 8.0);
    const Eigen::Matrix3d R =
        rot(heading, {0, 0, 1}) * rot(0.01 * std::sin(i / 5.0), {0, 1, 0}) * rot(0.01 * std::cos(i / 6.0), {1, 0, 0});
    poses.push_back(pose(R, position + Eigen::Vector3d(0, 0, 0.05 * std::sin(i / 4.0))));
    position += 0.6 * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
  }
  return poses;
}

/// A sequence folder of the simulated drive: scans, poses.txt (T_world_lidar), identity calib.
inline std::filesystem::path write_drive(const TempDir& dir, int frames) {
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

}  // namespace glidr::test
