// Preprocessing: the range filter, the first point per voxel, azimuth times and deskew.
#include "odometry/preprocessing.hpp"
#include "scene.hpp"
#include "test_util.hpp"

namespace glidr::odometry {
namespace {

using namespace test;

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

}  // namespace
}  // namespace glidr::odometry
