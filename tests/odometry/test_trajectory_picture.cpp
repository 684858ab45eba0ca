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

TEST(TrajectoryPicture, ThePathsKeepClearOfTheLegend) {
  // A path along x runs up the whole picture; with unnamed estimates and no title nothing but the
  // paths is drawn, and the legend's band (30 + 16 pixels a line) must stay white.
  const Trajectory truth = wavy_trajectory(80);
  std::vector<NamedTrajectory> estimates;
  for (int k = 0; k < 3; ++k) {
    Trajectory poses = truth;
    for (auto& T : poses) T(1, 3) += 0.5 * k;
    estimates.push_back({"", poses, data::Rgb{std::uint8_t(200 - 60 * k), 40, std::uint8_t(60 * k)}});
  }
  for (const Trajectory* ground_truth : {static_cast<const Trajectory*>(nullptr), &truth}) {
    auto image = trajectories_picture(estimates, ground_truth, "", 300);
    const int band = 30 + 16 * (3 + (ground_truth ? 1 : 0));
    int drawn = 0, in_band = 0;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x) {
        const bool white = image.at(x, y) == data::Rgb{255, 255, 255};
        drawn += !white;
        // The ground truth's label is drawn in the band: count only the estimates' colours there.
        in_band += y < band && !white && image.at(x, y) != data::Rgb{150, 150, 150};
      }
    EXPECT_GT(drawn, 300);
    EXPECT_EQ(in_band, 0) << (ground_truth ? "with" : "without") << " the ground truth";
  }
}

}  // namespace
}  // namespace glidr::odometry
