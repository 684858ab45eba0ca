// The glidr binary driven as a user would: outputs, exit codes and one-line errors.

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "test_util.hpp"

namespace glidr {
namespace {

using test::TempDir;

using Run = test::GlidrRun;

Run glidr(const std::string& args, const TempDir& dir) { return test::run_glidr(args, dir); }

std::string scan0() { return (test::kitti_sample() / "velodyne" / "000000.bin").string(); }

/// A failure prints exactly one line on stderr that names `what`.
void expect_one_line_error(const Run& run, int code, const std::string& what) {
  EXPECT_EQ(run.exit_code, code) << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find(what), std::string::npos) << run.err;
}

TEST(Cli, InfoReportsTheRealScan) {
  TempDir dir;
  const auto run = glidr("info " + scan0() + " --json", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto info = nlohmann::json::parse(run.out);
  EXPECT_EQ(info["points"], 124668);
  EXPECT_EQ(info["nonfinite"], 0);
  const auto labels = glidr("info " + (test::kitti_sample() / "labels" / "000000.label").string() + " --json", dir);
  EXPECT_EQ(nlohmann::json::parse(labels.out)["labels"]["255"], 88);
  const auto seq = glidr("info " + test::kitti_sample().string() + " --json", dir);
  EXPECT_EQ(nlohmann::json::parse(seq.out)["frames"], 3);
}

TEST(Cli, ProjectWritesDenseAndSparseImages) {
  TempDir dir;
  auto run = glidr(
      "project --in " + scan0() + " --out " + (dir / "ri.npy").string() + " --png " + (dir / "ri.png").string(), dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  auto array = data::read_npy(dir / "ri.npy");
  EXPECT_EQ(array.dtype, data::DType::Float32);
  EXPECT_EQ(array.shape, (std::vector<std::size_t>{3, 64, 1024}));
  EXPECT_TRUE(std::filesystem::exists(dir / "ri.png"));
  run = glidr("project --in " + scan0() + " --col-stride 8 --beam-stride 4 --out " + (dir / "s.npy").string(), dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(data::read_npy(dir / "s.npy").shape, (std::vector<std::size_t>{3, 16, 128}));
}

TEST(Cli, ConvertRoundTripsThroughPlyAndNpy) {
  TempDir dir;
  ASSERT_EQ(glidr("convert --in " + scan0() + " --out " + (dir / "a.ply").string(), dir).exit_code, 0);
  ASSERT_EQ(glidr("convert --in " + (dir / "a.ply").string() + " --out " + (dir / "a.bin").string(), dir).exit_code, 0);
  EXPECT_EQ(data::read_bin(dir / "a.bin").size(), 124668u);
  ASSERT_EQ(glidr("convert --in " + (dir / "a.bin").string() + " --out " + (dir / "a.npy").string(), dir).exit_code, 0);
  ASSERT_EQ(glidr("convert --in " + (dir / "a.npy").string() + " --out " + (dir / "b.bin").string(), dir).exit_code, 0);
  EXPECT_GT(data::read_bin(dir / "b.bin").size(), 40000u);
}

TEST(Cli, RealPcdFilesConvertAugmentAndMakeABag) {
  TempDir dir;
  const auto pcd = std::filesystem::path(GLIDR_SHARED_DIR) / "data" / "pcd-kitti-raw";
  ASSERT_EQ(
      glidr("convert --in " + (pcd / "000000000.pcd").string() + " --out " + (dir / "a.bin").string(), dir).exit_code,
      0);
  EXPECT_EQ(data::read_bin(dir / "a.bin").size(), 119978u);  // the header's count, not the file's trailing bytes
  ASSERT_EQ(glidr("convert --in " + (dir / "a.bin").string() + " --out " + (dir / "a.pcd").string(), dir).exit_code, 0);
  ASSERT_EQ(glidr("convert --in " + (dir / "a.pcd").string() + " --out " + (dir / "b.bin").string(), dir).exit_code, 0);
  EXPECT_EQ(data::read_bin(dir / "b.bin").size(), 119978u);
#ifdef GLIDR_HAS_TORCH
  // The real PCL file as a user's scan: its points are stored laser by laser, as KITTI raw's.
  const auto run =
      glidr("augment --in " + (pcd / "000000001.pcd").string() + " --out " + (dir / "out").string() + " --json", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["frames_by_elevation"], 0);
  EXPECT_EQ(data::read_labels(dir / "out" / "labels" / "000000001.label").size(), j["points_in"].get<std::size_t>());
  EXPECT_GT(j["points_in"].get<std::size_t>(), 100000u);
  EXPECT_GT(j["points_out"].get<std::size_t>(), 1000u);
  // A folder of PCD files is a sequence, and becomes a bag.
  std::filesystem::create_directories(dir / "seq" / "velodyne");
  for (const char* name : {"000000000.pcd", "000000001.pcd"})
    std::filesystem::copy_file(pcd / name, dir / "seq" / "velodyne" / name);
  ASSERT_EQ(glidr("convert --in " + (dir / "seq").string() + " --out " + (dir / "pcd.bag").string(), dir).exit_code, 0);
  const auto odometry = glidr("odometry --in " + (dir / "pcd.bag").string() + " --json", dir);
  ASSERT_EQ(odometry.exit_code, 0) << odometry.err;
  EXPECT_EQ(nlohmann::json::parse(odometry.out)["frames"], 2);
#endif
}

TEST(Cli, BadInputsFailWithOneLineNamingTheFile) {
  TempDir dir;
  test::write_bytes(dir / "cut.bin", std::string(33, '\1'));
  expect_one_line_error(glidr("info " + (dir / "cut.bin").string(), dir), 1, "cut.bin");
  expect_one_line_error(
      glidr("project --in " + (dir / "missing.bin").string() + " --out " + (dir / "o.npy").string(), dir), 1,
      "missing.bin");
  data::write_labels(dir / "few.label", {1, 2, 3});
  expect_one_line_error(glidr("project --in " + scan0() + " --labels " + (dir / "few.label").string() + " --out " +
                                  (dir / "o.npy").string(),
                              dir),
                        1, "few.label");
  expect_one_line_error(glidr("project --in " + scan0() + " --out " + (dir / "no/such/o.npy").string(), dir), 1,
                        "o.npy");
  expect_one_line_error(glidr("project --in " + scan0() + " --sensor hdl32 --out " + (dir / "o.npy").string(), dir), 2,
                        "hdl32");
  expect_one_line_error(glidr("project --in " + scan0() + " --col-stride 0 --out " + (dir / "o.npy").string(), dir), 2,
                        "stride");
  expect_one_line_error(glidr("frobnicate", dir), 2, "unknown command 'frobnicate'");
  expect_one_line_error(glidr("", dir), 2, "subcommand");
  // Nothing was written by the failed runs: the folder holds only the test's own inputs.
  EXPECT_FALSE(std::filesystem::exists(dir / "o.npy"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), std::filesystem::directory_iterator()), 2);
}

TEST(Cli, SimulateWritesTheLayoutAndRefusesBadParameters) {
  TempDir dir;
  const auto run = glidr("simulate --preset town-tiny --sequences 1 --frames 2 --out " + (dir / "sim").string(), dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto summary = nlohmann::json::parse(run.out);
  EXPECT_EQ(summary["frames"], 2);
  EXPECT_GT(summary["rays_per_s"].get<double>(), 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "sim/sequences/00/static/labels/000001.label"));
  EXPECT_TRUE(std::filesystem::exists(dir / "sim/pairs/train/dynamic/0.npy"));
  expect_one_line_error(glidr("simulate --preset city --out " + (dir / "x").string(), dir), 2, "unknown preset 'city'");
  expect_one_line_error(glidr("simulate --sensor custom:0:2:-20:1024 --out " + (dir / "x").string(), dir), 2,
                        "at least one beam");
  expect_one_line_error(glidr("simulate --max-range -5 --out " + (dir / "x").string(), dir), 2, "max range");
  expect_one_line_error(glidr("simulate --preset town-busy --traffic 4 --out " + (dir / "x").string(), dir), 2,
                        "--traffic 4 must be between 0 and 3");
  expect_one_line_error(glidr("simulate --preset town-busy --traffic nan --out " + (dir / "x").string(), dir), 2,
                        "--traffic");
  expect_one_line_error(glidr("simulate --frames 2 --out /proc/glidr-cannot-write", dir), 1, "glidr-cannot-write");
  EXPECT_FALSE(std::filesystem::exists(dir / "x"));
}

TEST(Cli, PairsPrintOneJsonLinePerFrameAndFailClearly) {
  TempDir dir;
  const auto root = test::kitti_sample().parent_path().parent_path().string();
  const auto run = glidr("pairs --in " + root + " --sequence 00 --out " + (dir / "p").string(), dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::istringstream lines(run.out);
  std::string line;
  int frames = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["frame"], frames++);
    for (const char* key : {"source_sector", "target_sector", "objects_moved", "points_moved", "points_occluded"})
      EXPECT_TRUE(j.contains(key));
  }
  EXPECT_EQ(frames, 3);
  expect_one_line_error(glidr("pairs --in " + root + " --sequence 05 --out " + (dir / "q").string(), dir), 1, "05");
  expect_one_line_error(glidr("pairs --in " + root + " --sequence 00 --sectors 1 --out " + (dir / "q").string(), dir),
                        2, "sectors");
}

TEST(Cli, ProjectTakesACustomFieldOfView) {
  TempDir dir;
  const auto run = glidr("project --in " + scan0() + " --fov-up 10 --fov-down -30 --height 32 --out " +
                             (dir / "a.npy").string() + " --json",
                         dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(nlohmann::json::parse(run.out)["outside_fov"], 0);  // the real scan spans +4 to -25 deg
  EXPECT_EQ(data::read_npy(dir / "a.npy").shape, (std::vector<std::size_t>{3, 32, 1024}));
  expect_one_line_error(
      glidr("project --in " + scan0() + " --fov-up -30 --fov-down 10 --out " + (dir / "b.npy").string(), dir), 2,
      "fov");
}

TEST(Cli, NonFinitePointsAreDroppedAndCounted) {
  TempDir dir;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  data::write_bin(dir / "nan.bin", {{10, 0, 0, 0}, {nan, 1, 1, 0}, {5, 5, std::numeric_limits<float>::infinity(), 0}});
  const auto run =
      glidr("project --in " + (dir / "nan.bin").string() + " --out " + (dir / "o.npy").string() + " --json", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(nlohmann::json::parse(run.out)["nonfinite"], 2);
  EXPECT_EQ(nlohmann::json::parse(glidr("info " + (dir / "nan.bin").string() + " --json", dir).out)["nonfinite"], 2);
}

TEST(Cli, HelpExitsZeroForEveryCommand) {
  TempDir dir;
  for (const char* command : {"", "info", "project", "convert", "bench"}) {
    const auto run = glidr(std::string(command) + " --help", dir);
    EXPECT_EQ(run.exit_code, 0) << command;
    EXPECT_NE(run.out.find("--help"), std::string::npos) << command;
  }
  // A bad progress pace fails every command (tests/cli/test_bad_input.cpp), but not the help.
  const auto help = test::run_glidr("info --help", dir, "GLIDR_PROGRESS_SECONDS=abc ");
  EXPECT_EQ(help.exit_code, 0) << help.err;
  EXPECT_NE(help.out.find("--help"), std::string::npos);
}

}  // namespace
}  // namespace glidr
