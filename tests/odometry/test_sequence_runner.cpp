// The sequence runner: the ground-truth loader (KITTI's camera poses become LiDAR poses; a count
// that does not match the scans is refused), odometry over a whole folder against the ray-cast
// drive, the frame limit, and the report.
#include "data/sequence.hpp"
#include "odometry/sequence_runner.hpp"
#include "scene.hpp"
#include "test_util.hpp"

namespace glidr::odometry {
namespace {

using namespace test;

TEST(SequenceRunner, KittiGroundTruthIsConvertedToLidarPoses) {
  const auto seq = data::open_sequence(kitti_frames());
  const auto truth = load_ground_truth(seq);
  EXPECT_EQ(truth.path, seq.poses);
  const auto expected = camera_to_lidar_poses(data::read_poses(seq.poses), data::read_calib(seq.calib).T_cam0_velo);
  ASSERT_EQ(truth.poses.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_TRUE(truth.poses[i].isApprox(expected[i], 1e-12)) << i;
  EXPECT_FALSE(data::read_calib(seq.calib).T_cam0_velo.isIdentity(1e-6));  // a real conversion
  // The sample without poses has no ground truth.
  EXPECT_TRUE(load_ground_truth(data::open_sequence(kitti_sample())).poses.empty());
}

TEST(SequenceRunner, RegistersTheDriveAndScoresItAgainstItsPoses) {
  TempDir dir;
  const auto folder = write_drive(dir, 10);
  SequenceRunOptions options;
  options.sequence = folder;
  const auto run = run_sequence(options);
  ASSERT_EQ(run.poses.size(), 10u);
  ASSERT_TRUE(run.score.has_value());
  EXPECT_LT(run.score->ate.rmse_m, 0.05);
  EXPECT_EQ(run.score->aligned.size(), 10u);
  const auto report = to_json(run);
  EXPECT_EQ(report["frames"], 10);
  EXPECT_EQ(report["gt"], (folder / "poses.txt").string());
  EXPECT_TRUE(report["kitti_t_err_pct"].is_null());  // a 6 m drive has no 100 m segment

  options.max_frames = 4;
  const auto cut = run_sequence(options);
  EXPECT_EQ(cut.poses.size(), 4u);
  EXPECT_EQ(cut.truth.poses.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_TRUE(cut.poses[i].isApprox(run.poses[i], 1e-12)) << i;

  data::write_poses(dir / "short.txt", drive(3));
  options.ground_truth = dir / "short.txt";
  EXPECT_ERROR_MENTIONS(run_sequence(options), "short.txt", "3 poses for 10 scans");
  std::filesystem::remove(folder / "poses.txt");
  options.ground_truth.clear();
  EXPECT_FALSE(run_sequence(options).score.has_value());
}

}  // namespace
}  // namespace glidr::odometry
