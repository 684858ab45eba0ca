// The real-KITTI SLAM evaluation against `glidr odometry`'s own runner (odometry/sequence_runner):
// its dense and sparse rows are the same registrations, scored from the judged frame on.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "data/sequence.hpp"
#include "eval/kitti_slam_eval.hpp"
#include "odometry/sequence_runner.hpp"
#include "ros_io/convert.hpp"
#include "test_util.hpp"

namespace glidr::eval {
namespace {

constexpr std::size_t kFrames = 30, kJudgeFrom = 20;

/// run_sequence's trajectory over frames kJudgeFrom.. scored like the evaluation's.
odometry::TrajectoryScore oracle(const data::ImageOptions& image, bool deskew) {
  odometry::SequenceRunOptions o;
  o.sequence = test::kitti_frames();
  o.image = image;
  o.max_frames = kFrames;
  o.odometry.deskew = deskew;
  const auto run = odometry::run_sequence(o);
  const auto cut = [](const odometry::Trajectory& t) { return odometry::Trajectory(t.begin() + kJudgeFrom, t.end()); };
  return odometry::score_trajectory(cut(run.poses), cut(run.truth.poses));
}

TEST(KittiSlamEval, DenseAndRawRowsAreTheOdometryRunnersScoredFromTheJudgedFrame) {
  test::TempDir dir;
  KittiSlamOptions options;
  options.sequence = test::kitti_frames();
  options.max_frames = kFrames;
  options.judge_from = kJudgeFrom;
  options.png_dir = dir / "png";
  const auto result = kitti_slam_evaluate(options);
  const auto& methods = result.at("00");
  ASSERT_EQ(methods.size(), 4u);  // dense, dense+deskew, raw, raw+deskew
  const auto check = [&](const std::string& name, const data::ImageOptions& image, bool deskew) {
    const auto expected = oracle(image, deskew);
    const auto& got = methods.at(name).trajectory;
    EXPECT_EQ(got.frames, kFrames - kJudgeFrom) << name;
    EXPECT_NEAR(got.ate.rmse_m, expected.ate.rmse_m, 1e-9) << name;
    EXPECT_NEAR(got.rpe.trans_rmse_m, expected.rpe.trans_rmse_m, 1e-9) << name;
    EXPECT_NEAR(got.rpe.rot_rmse_deg, expected.rpe.rot_rmse_deg, 1e-9) << name;
  };
  check("dense", {}, false);
  check("dense+deskew", {}, true);
  check("raw", data::ImageOptions::sparse(options.sensor), false);  // hdl64-rings, the default
  check("raw+deskew", data::ImageOptions::sparse(options.sensor), true);
  // Real scans register well where the official poses hold (about 0.86 m a frame there).
  EXPECT_LT(methods.at("dense").trajectory.ate.rmse_m, 0.10);
  EXPECT_LT(methods.at("dense").trajectory.rpe.trans_rmse_m, 0.05);
  // The rigidity is of the points, the same with deskewing on or off; dense frames overlap closer.
  EXPECT_GT(methods.at("dense").rigidity_m, 0.0);
  EXPECT_EQ(methods.at("dense").rigidity_m, methods.at("dense+deskew").rigidity_m);
  EXPECT_LT(methods.at("dense").rigidity_m, methods.at("raw").rigidity_m);
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "png/slam-00.png"));
  const auto md = to_markdown(result, kitti_slam_methods(options));
  EXPECT_NE(md.find("| raw+deskew |"), std::string::npos) << md;
}

TEST(KittiSlamEval, MethodsAreEachModelInputUnderEachDeskewSetting) {
  KittiSlamOptions options;
  options.models = {{"m", "m.pt"}};
  options.slam_points = {augment::SlamPoints::Masked, augment::SlamPoints::Hybrid};
  options.deskew = {true};
  EXPECT_EQ(kitti_slam_methods(options),
            (std::vector<std::string>{"dense+deskew", "raw+deskew", "m/masked+deskew", "m/hybrid+deskew"}));
}

TEST(KittiSlamEval, WithoutPosesTheDenseOdometryIsTheReferenceAndABagScoresAsItsFolder) {
  test::TempDir dir;
  const auto source = data::open_sequence(test::kitti_frames());
  std::filesystem::create_directories(dir / "seq" / "velodyne");  // the scans alone: no poses, no calib
  for (std::size_t i = 0; i < kFrames; ++i)
    std::filesystem::copy_file(source.scans[i], dir / "seq" / "velodyne" / source.scans[i].filename());
  ros_io::sequence_to_bag(dir / "seq", dir / "seq.bag", {});
  KittiSlamOptions options;
  options.judge_from = kJudgeFrom;
  options.deskew = {false};
  options.sequence = dir / "seq";
  const auto folder = kitti_slam_evaluate(options).at("seq");
  options.sequence = dir / "seq.bag";
  const auto bag = kitti_slam_evaluate(options).at("seq");
  // The oracle: glidr odometry's runner on the dense and the sparse scans, the sparse scored
  // against the dense from the judged frame on.
  odometry::SequenceRunOptions o;
  o.sequence = dir / "seq";
  const auto dense = odometry::run_sequence(o);
  o.image = data::ImageOptions::sparse(options.sensor);
  const auto sparse = odometry::run_sequence(o);
  const auto cut = [](const odometry::Trajectory& t) { return odometry::Trajectory(t.begin() + kJudgeFrom, t.end()); };
  const auto expected = odometry::score_trajectory(cut(sparse.poses), cut(dense.poses));
  for (const auto* result : {&folder, &bag}) {
    const auto& raw = result->at("raw").trajectory;
    EXPECT_NEAR(raw.ate.rmse_m, expected.ate.rmse_m, 1e-9);
    EXPECT_NEAR(raw.gap_rms_m, expected.gap_rms_m, 1e-9);
    EXPECT_NEAR(raw.distance_m, odometry::path_length_m(cut(sparse.poses)), 1e-9);
    EXPECT_NEAR(raw.reference_distance_m, odometry::path_length_m(cut(dense.poses)), 1e-9);
    EXPECT_GT(raw.reference_distance_m, 5.0);  // frames 20-29 of KITTI 00: about 0.9 m a frame
    const auto& reference = result->at("dense").trajectory;
    EXPECT_LT(reference.ate.rmse_m, 1e-9);  // the reference against itself
    EXPECT_EQ(reference.gap_rms_m, 0.0);
    EXPECT_EQ(reference.distance_m, reference.reference_distance_m);
  }
}

std::filesystem::path dir_less_bag() {
  return std::filesystem::temp_directory_path() / "glidr-no-such-folder" / "none.bag";
}

TEST(KittiSlamEval, TooFewFramesToJudgeOrAMissingSequenceFailNamingIt) {
  KittiSlamOptions options;
  options.sequence = test::kitti_sample();  // three frames, no poses
  EXPECT_ERROR_MENTIONS(kitti_slam_evaluate(options), "3 frames", "judged from frame 20");
  options.sequence = dir_less_bag();
  EXPECT_ERROR_MENTIONS(kitti_slam_evaluate(options), "none.bag", "no such file");
  options.sequence = test::kitti_frames();
  options.max_frames = kJudgeFrom + 1;
  EXPECT_ERROR_MENTIONS(kitti_slam_evaluate(options), "judged from frame 20");
  options.sequence = test::kitti_frames() / "missing";
  EXPECT_ERROR_MENTIONS(kitti_slam_evaluate(options), "missing");
}

}  // namespace
}  // namespace glidr::eval
