// The bird's-eye trajectory picture.
#include "odometry/trajectory_picture.hpp"
#include "scene.hpp"
#include "test_util.hpp"

namespace glidr::odometry {
namespace {

using namespace test;

TEST(TrajectoryPicture, DrawsBothTrajectoriesAndTheStart) {
  const Trajectory truth = wavy_trajectory(50);
  Trajectory estimate = truth;
  for (auto& T : estimate) T(1, 3) += 2.0;
  const auto image = trajectory_picture(estimate, &truth, "", 200);
  ASSERT_EQ(image.width, 200);
  int grey = 0, coloured = 0, black = 0;
  for (const auto& p : image.pixels) {
    grey += p == data::Rgb{150, 150, 150};
    black += p == data::Rgb{0, 0, 0};
    coloured += p[0] != p[1] || p[1] != p[2];
  }
  EXPECT_GT(grey, 50);
  EXPECT_GT(coloured, 50);
  EXPECT_EQ(black, 81);  // the start square; an empty title draws nothing
  int titled = 0;
  for (const auto& p : trajectory_picture(estimate, &truth, "odometry", 200).pixels) titled += p == data::Rgb{0, 0, 0};
  EXPECT_GT(titled, 81 + 20);  // the title's letters
}

}  // namespace
}  // namespace glidr::odometry
