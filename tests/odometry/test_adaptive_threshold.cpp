// KISS-ICP's adaptive threshold.
#include "odometry/adaptive_threshold.hpp"
#include "scene.hpp"
#include "test_util.hpp"

namespace glidr::odometry {
namespace {

using namespace test;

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

}  // namespace
}  // namespace glidr::odometry
