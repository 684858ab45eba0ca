// The rigidity figure: zero for a rigid scene seen under its true motion, the cap for frames that
// share nothing, and a known value for a known jitter.
#include "odometry/rigidity.hpp"
#include "scene.hpp"
#include "test_util.hpp"

namespace glidr::odometry {
namespace {

using namespace test;

Points3d grid(double spacing) {
  Points3d points;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) points.emplace_back(i * spacing, j * spacing, 0.0);
  return points;
}

TEST(Rigidity, ARigidSceneUnderItsTrueMotionScoresZero) {
  const Points3d world = grid(0.5);
  RigidityMeter meter;
  EXPECT_EQ(meter.rigidity_m(), 0.0);
  for (int t = 0; t < 5; ++t) {
    const Eigen::Matrix4d T = pose(rot(0.1 * t, {0, 0, 1}), {0.3 * t, -0.2 * t, 0.01 * t});
    Points3d lidar;  // the scene seen from T: p_lidar = T^-1 p_world
    for (const auto& p : world) lidar.push_back(T.topLeftCorner<3, 3>().transpose() * (p - T.topRightCorner<3, 1>()));
    meter.add(lidar, T);
  }
  EXPECT_NEAR(meter.rigidity_m(), 0.0, 1e-9);
}

TEST(Rigidity, AShiftedFrameScoresItsShiftAndUnrelatedFramesTheCap) {
  RigidityMeter meter(1.0);
  meter.add(grid(0.5), Eigen::Matrix4d::Identity());
  Points3d shifted = grid(0.5);
  for (auto& p : shifted) p.z() += 0.2;  // every point 0.2 m off the previous frame's surface
  meter.add(shifted, Eigen::Matrix4d::Identity());
  EXPECT_NEAR(meter.rigidity_m(), 0.2, 1e-9);
  RigidityMeter far(1.0);
  far.add(grid(0.5), Eigen::Matrix4d::Identity());
  far.add(grid(0.5), translation(0, 0, 50));  // nothing within the cap
  EXPECT_NEAR(far.rigidity_m(), 1.0, 1e-12);
}

}  // namespace
}  // namespace glidr::odometry
