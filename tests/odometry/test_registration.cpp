// ICP on the ray-cast parking hall: a known motion between two sweeps.
#include <Eigen/Eigenvalues>
#include <cmath>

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

/// constraint_along by brute force over the map's points.
double constraint_by_brute_force(const Points3d& source, const VoxelHashMap& map, const Eigen::Matrix4d& T,
                                 const Eigen::Vector3d& direction, double radius) {
  const auto cloud = map.point_cloud();
  const Eigen::Vector3d d = direction.normalized();
  double sum = 0.0, weight = 0.0;
  for (const auto& s : source) {
    const Eigen::Vector3d p = T.topLeftCorner<3, 3>() * s + T.topRightCorner<3, 1>();
    Points3d near;
    for (const auto& q : cloud)
      if ((q - p).norm() <= radius) near.push_back(q);
    if (near.size() < 5) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& q : near) mean += q / double(near.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto& q : near) C += (q - mean) * (q - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(C);
    const Eigen::Vector3d l = eigen.eigenvalues();
    const double planarity = (l(1) - l(0)) / l(2), along = d.dot(eigen.eigenvectors().col(0));
    sum += planarity * along * along;
    weight += planarity;
  }
  return sum / weight;
}

TEST(Registration, ConstraintAlongADirectionIsOneAcrossAWallAndNearZeroAlongIt) {
  // A wall across x (x = 5) and the floor, sampled on a 0.1 m grid.
  VoxelHashMap map(1.0, 200);
  Points3d wall, floor;
  for (double a = -3; a <= 3; a += 0.1) {
    for (double b = -1.7; b <= 2; b += 0.1) wall.emplace_back(5.0, a, b);
    for (double b = -3; b <= 3; b += 0.1) floor.emplace_back(b, a, -1.7);
  }
  map.add_points(wall);
  map.add_points(floor);
  const Points3d on_wall = {{5, 0.3, 0.2}, {5, -1.2, 1.1}, {5, 2.1, -0.5}};
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  EXPECT_GT(constraint_along(on_wall, map, I, {1, 0, 0}, 0.5), 0.99);
  EXPECT_LT(constraint_along(on_wall, map, I, {0, 1, 0}, 0.5), 0.1);
  const Points3d on_floor = {{0.3, 0.2, -1.7}, {-1.5, 1.0, -1.7}};
  EXPECT_LT(constraint_along(on_floor, map, I, {1, 0, 0}, 0.5), 0.1);
  EXPECT_GT(constraint_along(on_floor, map, I, {0, 0, 1}, 0.5), 0.99);
  // The hall: the same as by brute force, in any direction and at any pose.
  const Scene scene;
  std::mt19937 rng(4);
  VoxelHashMap hall(1.0, 20);
  hall.add_points(voxel_downsample(to_points(scene.scan(translation(-15, -3, 1.73), rng)), 0.5));
  const Points3d source = voxel_downsample(to_points(scene.scan(translation(-14.4, -3, 1.73), rng)), 1.5);
  const Eigen::Matrix4d T = translation(-14.4, -3.1, 1.73);
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.3, -2, 0.5)})
    EXPECT_NEAR(constraint_along(source, hall, T, d, 1.0), constraint_by_brute_force(source, hall, T, d, 1.0), 1e-9);
  EXPECT_TRUE(std::isnan(constraint_along(source, VoxelHashMap(1.0, 20), T, {1, 0, 0}, 1.0)));
}

}  // namespace
}  // namespace glidr::odometry
