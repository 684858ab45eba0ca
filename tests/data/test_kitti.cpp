// KITTI and SemanticKITTI files: round trips, the real sample scans, bad input.
#include <cmath>
#include <fstream>
#include <limits>
#include <map>

#include <Eigen/Geometry>

#include "data/kitti.hpp"
#include "data/semantic_kitti.hpp"
#include "data/sequence.hpp"
#include "test_util.hpp"

namespace glidr::data {
namespace {

using test::TempDir;

TEST(Kitti, BinRoundTripIsByteExact) {
  TempDir dir;
  Scan scan = {
      {1.f, 2.f, 3.f, 0.5f}, {-4.f, 5.5f, -6.f, 0.f}, {std::numeric_limits<float>::quiet_NaN(), 0.f, 1.f, 1.f}};
  write_bin(dir / "a.bin", scan);
  EXPECT_EQ(std::filesystem::file_size(dir / "a.bin"), 48u);
  const Scan back = read_bin(dir / "a.bin");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[1].y, 5.5f);
  EXPECT_EQ(back[0].intensity, 0.5f);
  EXPECT_TRUE(std::isnan(back[2].x));  // kept: the projection drops and counts it
}

TEST(Kitti, BinOfMisalignedSizeIsRefusedNamingTheFile) {
  TempDir dir;
  test::write_bytes(dir / "bad.bin", std::string(17, '\0'));
  EXPECT_ERROR_MENTIONS(read_bin(dir / "bad.bin"), "bad.bin", "17 bytes", "multiple of 16");
  EXPECT_ERROR_MENTIONS(read_bin(dir / "missing.bin"), "missing.bin", "no such file");
  EXPECT_ERROR_MENTIONS(read_bin(dir.path()), "not a regular file");
}

TEST(Kitti, AScanClaimingBillionsOfPointsIsRefusedBeforeAllocation) {
  TempDir dir;
  // Sparse files: 4 billion points of a scan, 2^27 + 1 labels; nothing of them is on disk.
  { std::ofstream(dir / "huge.bin"); }
  std::filesystem::resize_file(dir / "huge.bin", std::uintmax_t(4) << 34);
  EXPECT_ERROR_MENTIONS(read_bin(dir / "huge.bin"), "huge.bin", "4294967296 points", "more than");
  { std::ofstream(dir / "huge.label"); }
  std::filesystem::resize_file(dir / "huge.label", ((std::uintmax_t(1) << 27) + 1) * 4);
  EXPECT_ERROR_MENTIONS(read_labels(dir / "huge.label"), "huge.label", "more than");
  { std::ofstream(dir / "poses.txt"); }
  std::filesystem::resize_file(dir / "poses.txt", std::uintmax_t(3) << 30);
  EXPECT_ERROR_MENTIONS(read_poses(dir / "poses.txt"), "poses.txt", "more than the 1 GiB");
}

TEST(Kitti, EmptyBinIsAnEmptyScan) {
  TempDir dir;
  test::write_bytes(dir / "empty.bin", "");
  EXPECT_TRUE(read_bin(dir / "empty.bin").empty());
}

TEST(Kitti, LabelsRoundTripAndSplitIntoSemanticAndInstance) {
  TempDir dir;
  const std::vector<std::uint32_t> labels = {make_label(10, 7), make_label(40, 0), make_label(252, 65535)};
  write_labels(dir / "a.label", labels);
  const auto back = read_labels(dir / "a.label", 3);
  EXPECT_EQ(back, labels);
  EXPECT_EQ(semantic_id(back[0]), 10);
  EXPECT_EQ(instance_id(back[0]), 7);
  EXPECT_EQ(instance_id(back[2]), 65535);
  EXPECT_ERROR_MENTIONS(read_labels(dir / "a.label", 4), "a.label", "label count 3", "4 points");
  test::write_bytes(dir / "odd.label", "abcdef");
  EXPECT_ERROR_MENTIONS(read_labels(dir / "odd.label"), "odd.label", "multiple of 4");
}

TEST(Kitti, PosesRoundTripAndRejectMalformedLines) {
  TempDir dir;
  Eigen::Matrix4d a = Eigen::Matrix4d::Identity(), b = Eigen::Matrix4d::Identity();
  b.block<3, 3>(0, 0) = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.block<3, 1>(0, 3) = Eigen::Vector3d(1.25, -2.5, 0.125);
  write_poses(dir / "poses.txt", {a, b});
  const auto poses = read_poses(dir / "poses.txt");
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_TRUE(poses[1].isApprox(b, 1e-11));
  EXPECT_EQ(poses[1](3, 3), 1.0);

  test::write_bytes(dir / "short.txt", "1 0 0 0 0 1 0 0 0 0 1\n");
  EXPECT_ERROR_MENTIONS(read_poses(dir / "short.txt"), "short.txt", "line 1", "expected 12 numbers, found 11");
  test::write_bytes(dir / "word.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 x 0 1 0 0 0 0 1 0\n");
  EXPECT_ERROR_MENTIONS(read_poses(dir / "word.txt"), "word.txt", "line 2", "not a number");
  test::write_bytes(dir / "nan.txt", "1 0 0 nan 0 1 0 0 0 0 1 0\n");
  EXPECT_ERROR_MENTIONS(read_poses(dir / "nan.txt"), "nan.txt", "non-finite");
  test::write_bytes(dir / "crlf.txt", "1 0 0 0 0 1 0 0 0 0 1 0\r\n\r\n");
  EXPECT_EQ(read_poses(dir / "crlf.txt").size(), 1u);
}

TEST(Kitti, CalibAndTimesRoundTrip) {
  TempDir dir;
  Calibration calib;
  calib.projections["P0"] = Eigen::Matrix<double, 3, 4>::Constant(2.0);
  calib.T_cam0_velo.block<3, 3>(0, 0) << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  write_calib(dir / "calib.txt", calib);
  const auto back = read_calib(dir / "calib.txt");
  EXPECT_TRUE(back.T_cam0_velo.isApprox(calib.T_cam0_velo));
  EXPECT_TRUE(back.projections.at("P0").isApprox(calib.projections["P0"]));
  test::write_bytes(dir / "no_tr.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_ERROR_MENTIONS(read_calib(dir / "no_tr.txt"), "no_tr.txt", "Tr");

  write_times(dir / "times.txt", {0.0, 0.1, 0.2});
  const auto times = read_times(dir / "times.txt");
  ASSERT_EQ(times.size(), 3u);
  EXPECT_NEAR(times[2], 0.2, 1e-12);
}

TEST(Kitti, RealSampleScansHaveTheirPublishedCounts) {
  const auto seq = open_sequence(test::kitti_sample());
  ASSERT_EQ(seq.frames(), 3u);
  ASSERT_TRUE(seq.has_labels());
  const std::size_t counts[] = {124668, 124605, 124478};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto scan = read_bin(seq.scans[i]);
    EXPECT_EQ(scan.size(), counts[i]);
    EXPECT_EQ(read_labels(seq.labels[i], (long long)scan.size()).size(), counts[i]);
  }
}

TEST(Kitti, RealFrameZeroLabelHistogramMatchesSourceMd) {
  const auto labels = read_labels(test::kitti_sample() / "labels" / "000000.label");
  std::map<int, int> histogram;
  for (auto label : labels) ++histogram[semantic_id(label)];
  const std::map<int, int> expected = {{0, 2184},   {1, 4},    {10, 4234}, {40, 34228}, {44, 3268},  {48, 26360},
                                       {50, 18268}, {51, 370}, {52, 1471}, {60, 1053},  {70, 27123}, {71, 1192},
                                       {72, 2964},  {80, 532}, {81, 102},  {99, 1227},  {255, 88}};
  EXPECT_EQ(histogram, expected);
}

TEST(SemanticKitti, MovableClassesAreExactlyTheVehiclesPeopleAndMovingIds) {
  for (int id : {10, 11, 13, 15, 16, 18, 20, 30, 31, 32, 252, 253, 254, 255, 256, 257, 258, 259}) {
    EXPECT_TRUE(is_movable(std::uint16_t(id))) << id;
  }
  for (int id : {0, 1, 40, 44, 48, 49, 50, 51, 52, 60, 70, 71, 72, 80, 81, 99, 1234}) {
    EXPECT_FALSE(is_movable(std::uint16_t(id))) << id;
  }
  EXPECT_EQ(class_name(255), "moving-motorcyclist");
  EXPECT_EQ(class_name(1234), "unknown");
}

TEST(SemanticKitti, MovingClassesAreExactlyTheMovingIds) {
  // Every id of the table: moving exactly when its name says so (a parked car is movable only).
  for (const auto& c : semantic_classes()) {
    EXPECT_EQ(is_moving(c.id), class_name(c.id).rfind("moving-", 0) == 0) << c.id;
  }
  EXPECT_FALSE(is_moving(251));  // LiDAR-MOS's dynamic label, not a SemanticKITTI class
  EXPECT_FALSE(is_moving(260));
}

TEST(Sequence, LabelFilesMustPairWithScans) {
  TempDir dir;
  std::filesystem::create_directories(dir / "seq/velodyne");
  std::filesystem::create_directories(dir / "seq/labels");
  write_bin(dir / "seq/velodyne/000000.bin", {{1, 2, 3, 0}});
  write_bin(dir / "seq/velodyne/000001.bin", {{1, 2, 3, 0}});
  write_labels(dir / "seq/labels/000000.label", {10});
  EXPECT_ERROR_MENTIONS(open_sequence(dir / "seq"), "labels", "1 label files for 2 scans");
  write_labels(dir / "seq/labels/000002.label", {10});
  EXPECT_ERROR_MENTIONS(open_sequence(dir / "seq"), "000002.label", "does not pair");
  EXPECT_ERROR_MENTIONS(open_sequence(dir / "nothing"), "nothing", "no such sequence folder");
}

}  // namespace
}  // namespace glidr::data
