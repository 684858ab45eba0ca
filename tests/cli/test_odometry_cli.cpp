// `glidr odometry` driven as a user would: the rate and errors against the sequence's poses, the
// real KITTI frames without ground truth, the kernel scale, and failures that name the file.
#include <nlohmann/json.hpp>

#include "data/kitti.hpp"
#include "odometry/scene.hpp"
#include "test_util.hpp"

namespace glidr {
namespace {

using namespace test;

using Run = test::GlidrRun;

Run glidr(const std::string& args, const TempDir& dir) { return test::run_glidr(args, dir); }

TEST(Cli, OdometryReportsRateAndErrorsAgainstTheSequencePoses) {
  TempDir dir;
  const auto seq = write_drive(dir, 12);
  const auto run = glidr("odometry --in " + seq.string() + " --out " + (dir / "est.txt").string() + " --png " +
                             (dir / "traj.png").string() + " --json",
                         dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto report = nlohmann::json::parse(run.out);
  EXPECT_EQ(report["frames"], 12);
  EXPECT_GT(report["hz"].get<double>(), 0.0);
  EXPECT_LT(report["ate_m"].get<double>(), 0.05);
  EXPECT_LT(report["rpe_trans_m"].get<double>(), 0.05);
  EXPECT_LT(report["rpe_rot_deg"].get<double>(), 0.5);
  EXPECT_TRUE(report.contains("kitti_t_err_pct"));  // null: a 7 m drive has no 100 m segment
  EXPECT_EQ(data::read_poses(dir / "est.txt").size(), 12u);
  EXPECT_GT(std::filesystem::file_size(dir / "traj.png"), 100u);
  EXPECT_NE(run.err.find("12/12 frames"), std::string::npos) << run.err;
}

TEST(Cli, OdometryOfTheRealFramesWithoutGroundTruth) {
  TempDir dir;
  const auto run = glidr("odometry --in " + test::kitti_sample().string() + " --beam-stride 4 --json", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto report = nlohmann::json::parse(run.out);
  EXPECT_EQ(report["frames"], 3);
  EXPECT_FALSE(report.contains("ate_m"));
}

TEST(Cli, OdometryTakesTheKernelScale) {
  // The real frames (their residuals are not all zero, as a synthetic drive's are): a kernel of a
  // thousand sigma weighs every correspondence within the gate almost alike, which moves the
  // poses; both are still an odometry of the drive (ATE from frame 0, whose poses are off).
  TempDir dir;
  std::vector<std::vector<Eigen::Matrix4d>> poses;
  for (const std::string factor : {"1", "1000"}) {
    const auto out = dir / ("est-" + factor + ".txt");
    const auto run = glidr("odometry --in " + test::kitti_frames().string() + " --max-frames 30 --out " + out.string() +
                               " --json --kernel-scale-factor " + factor,
                           dir);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_LT(nlohmann::json::parse(run.out)["ate_m"].get<double>(), 1.0) << factor;
    poses.push_back(data::read_poses(out));
  }
  ASSERT_EQ(poses[0].size(), 30u);
  ASSERT_EQ(poses[1].size(), 30u);
  double largest = 0;
  for (std::size_t i = 0; i < poses[0].size(); ++i)
    largest = std::max(largest, (poses[0][i] - poses[1][i]).cwiseAbs().maxCoeff());
  EXPECT_GT(largest, 1e-4);
}

TEST(Cli, APartialScanIsRegisteredByElevationAndTheRunGoesOn) {
  TempDir dir;
  std::filesystem::create_directories(dir / "seq" / "velodyne");
  const auto frames = test::kitti_frames() / "velodyne";
  for (const char* name : {"000000.bin", "000001.bin"})
    std::filesystem::copy_file(frames / name, dir / "seq" / "velodyne" / name);
  Scan partial = data::read_bin(frames / "000002.bin");
  partial.resize(partial.size() * 6 / 10);  // its first lasers only
  data::write_bin(dir / "seq" / "velodyne" / "000002.bin", partial);
  std::vector<std::string> commands = {"odometry --json --beam-stride 4 --col-stride 8 --sensor hdl64-rings --in "};
#ifdef GLIDR_HAS_TORCH
  commands.push_back(
      "slam-eval --judge-from 0 --deskew off --kitti ");  // no poses: the dense odometry is the reference
#endif
  for (const auto& command : commands) {
    const auto run = glidr(command + (dir / "seq").string(), dir);
    EXPECT_EQ(run.exit_code, 0) << command << run.err;
    EXPECT_NE(run.err.find("000002.bin: projected by elevation (the scan's point order gives"), std::string::npos)
        << command << run.err;
    EXPECT_EQ(run.err.find("000001.bin: projected"), std::string::npos)
        << command << run.err;  // whole scans keep their lasers
  }
}

TEST(Cli, OdometryFailuresNameTheFile) {
  TempDir dir;
  auto run = glidr("odometry --in " + (dir / "nowhere").string(), dir);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find("nowhere"), std::string::npos) << run.err;
  const auto seq = write_drive(dir, 3);
  data::write_poses(dir / "short.txt", drive(2));
  run = glidr("odometry --in " + seq.string() + " --gt " + (dir / "short.txt").string(), dir);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("short.txt: 2 poses for 3 scans"), std::string::npos) << run.err;
  run = glidr("odometry --in " + seq.string() + " --source nothing", dir);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("nothing"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace glidr
