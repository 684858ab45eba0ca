// ICP on the ray-cast parking hall: a known motion between two sweeps.
#include "odometry/preprocessing.hpp"
#include "odometry/registration.hpp"
#include "odometry/se3.hpp"
#include "odometry/voxel_hash_map.hpp"
#include "scene.hpp"
#include "test_util.hpp"

namespace glidr::odometry {
namespace {

using namespace test;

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

}  // namespace
}  // namespace glidr::odometry
