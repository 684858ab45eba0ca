// PointCloud2 and bags: clouds built field by field, sequences of real KITTI frames through a bag
// and back bit for bit, and the bad clouds and bags a user can hand us.
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "core/atomic_file.hpp"
#include "data/kitti.hpp"
#include "data/sequence.hpp"
#include "ros_io/bag.hpp"
#include "ros_io/convert.hpp"
#include "ros_io/point_cloud.hpp"
#include "test_util.hpp"

#include <rosbag/bag.h>
#include <std_msgs/String.h>

namespace glidr::ros_io {
namespace {

using test::TempDir;
using Field = sensor_msgs::PointField;

const Scan kCloud = {{1.5f, -2.f, 0.25f, 0.5f}, {-40.f, 3.f, -1.75f, 0.f}, {std::numeric_limits<float>::quiet_NaN(), 0.f, 1.f, 1.f}};

Field field(const std::string& name, std::uint32_t offset, std::uint8_t datatype) {
  Field f;
  f.name = name;
  f.offset = offset;
  f.datatype = datatype;
  f.count = 1;
  return f;
}

template <class T>
void put(std::vector<std::uint8_t>& data, std::size_t at, T value) {
  std::memcpy(data.data() + at, &value, sizeof value);
}

/// An organised 2 x 2 cloud as an Ouster or a driver with padding writes it: intensity (uint16)
/// before float64 x, y, z, a 32-byte point and 8 bytes of padding at each row's end.
sensor_msgs::PointCloud2 padded_cloud(const Scan& four) {
  sensor_msgs::PointCloud2 c;
  c.height = 2;
  c.width = 2;
  c.point_step = 32;
  c.row_step = 2 * 32 + 8;
  c.fields = {field("intensity", 0, Field::UINT16), field("x", 8, Field::FLOAT64), field("y", 16, Field::FLOAT64), field("z", 24, Field::FLOAT64)};
  c.data.assign(2 * c.row_step, 0xAB);
  for (std::size_t i = 0; i < 4; ++i) {
    const std::size_t at = (i / 2) * c.row_step + (i % 2) * c.point_step;
    put<std::uint16_t>(c.data, at, std::uint16_t(four[i].intensity));
    put<double>(c.data, at + 8, four[i].x);
    put<double>(c.data, at + 16, four[i].y);
    put<double>(c.data, at + 24, four[i].z);
  }
  return c;
}

TEST(PointCloud, ToCloudThenBackIsExactWithLabels) {
  const std::vector<std::uint32_t> labels = {9, 251, 9};
  const auto cloud = to_cloud(kCloud, 12.5, "velodyne", &labels);
  EXPECT_EQ(cloud.header.frame_id, "velodyne");
  EXPECT_EQ(cloud.header.stamp.toSec(), 12.5);
  EXPECT_EQ(cloud.point_step, 20u);
  EXPECT_FALSE(cloud.is_dense);  // a NaN point
  const Scan back = from_cloud(cloud);
  ASSERT_EQ(back.size(), kCloud.size());
  EXPECT_EQ(std::memcmp(back.data() + 0, kCloud.data() + 0, 16), 0);
  EXPECT_EQ(back[1].z, -1.75f);
  EXPECT_TRUE(std::isnan(back[2].x));
  EXPECT_EQ(cloud_labels(cloud), labels);
  EXPECT_ERROR_MENTIONS(cloud_labels(to_cloud(kCloud, 0, "v")), "no uint32 label field");
  const std::vector<std::uint32_t> short_labels = {9};
  EXPECT_ERROR_MENTIONS(to_cloud(kCloud, 0, "v", &short_labels), "1 labels for 3 points");
}

TEST(PointCloud, FieldsInAnyOrderTypeAndPaddingRead) {
  const Scan four = {{1.f, 2.f, 3.f, 7.f}, {4.f, 5.f, 6.f, 300.f}, {-1.f, -2.f, -3.f, 0.f}, {0.5f, 0.25f, 0.125f, 65535.f}};
  const Scan read = from_cloud(padded_cloud(four));
  ASSERT_EQ(read.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(read[i].x, four[i].x);
    EXPECT_EQ(read[i].z, four[i].z);
    EXPECT_EQ(read[i].intensity, four[i].intensity);
  }
  auto no_intensity = padded_cloud(four);
  no_intensity.fields.erase(no_intensity.fields.begin());
  EXPECT_EQ(from_cloud(no_intensity)[1].intensity, 0.f);
  auto empty = padded_cloud(four);
  empty.width = 0;
  EXPECT_TRUE(from_cloud(empty).empty());
}

TEST(PointCloud, BadCloudsAreRefusedSayingWhy) {
  const Scan four(4, {1.f, 2.f, 3.f, 4.f});
  auto partial = padded_cloud(four);
  partial.data.resize(partial.data.size() - 1);
  EXPECT_ERROR_MENTIONS(from_cloud(partial), "partial message");
  auto no_z = padded_cloud(four);
  no_z.fields.pop_back();
  EXPECT_ERROR_MENTIONS(from_cloud(no_z), "no x, y, z");
  auto int_x = padded_cloud(four);
  int_x.fields[1].datatype = Field::INT32;
  EXPECT_ERROR_MENTIONS(from_cloud(int_x), "field x is not float32");
  auto outside = padded_cloud(four);
  outside.fields[3].offset = 28;
  EXPECT_ERROR_MENTIONS(from_cloud(outside), "field z at byte 28 lies outside the 32-byte point");
  auto rows = padded_cloud(four);
  rows.row_step = 10;
  EXPECT_ERROR_MENTIONS(from_cloud(rows), "row_step 10");
  auto big = padded_cloud(four);
  big.is_bigendian = true;
  EXPECT_ERROR_MENTIONS(from_cloud(big), "big-endian");
  auto unknown = padded_cloud(four);
  unknown.fields[0].datatype = 42;
  EXPECT_ERROR_MENTIONS(from_cloud(unknown), "unknown datatype 42");
}

/// The first `frames` real KITTI 00 frames (with their times) as a sequence folder.
std::filesystem::path real_sequence(const TempDir& dir, std::size_t frames) {
  const auto source = data::open_sequence(test::kitti_frames());
  const auto seq = dir / "seq";
  std::filesystem::create_directories(seq / "velodyne");
  for (std::size_t i = 0; i < frames; ++i) std::filesystem::copy_file(source.scans[i], seq / "velodyne" / source.scans[i].filename());
  return seq;
}

TEST(Bag, RealSequenceToBagAndBackIsBitForBit) {
  TempDir dir;
  const auto seq = real_sequence(dir, 3);
  data::write_times(seq / "times.txt", {0.0, 0.103, 0.207});
  EXPECT_EQ(sequence_to_bag(seq, dir / "scans.bag", {"/points", "lidar"}), 3u);
  BagReader reader(dir / "scans.bag");
  EXPECT_EQ(reader.topic(), "/points");
  EXPECT_EQ(reader.size(), 3u);
  EXPECT_EQ(bag_to_sequence(dir / "scans.bag", dir / "back", {}), 3u);
  const auto original = data::open_sequence(seq), back = data::open_sequence(dir / "back");
  ASSERT_EQ(back.frames(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(read_file(back.scans[i]), read_file(original.scans[i])) << i;
  const auto times = data::read_times(back.times);
  ASSERT_EQ(times.size(), 3u);
  EXPECT_NEAR(times[1], 0.103, 1e-9);
  StampedScan scan;
  BagReader again(dir / "scans.bag", "/points");
  ASSERT_TRUE(again.next(scan));
  EXPECT_EQ(scan.frame_id, "lidar");
}

TEST(Bag, WithoutTimesScansAreStampedAtTenHertz) {
  TempDir dir;
  const auto seq = real_sequence(dir, 2);
  sequence_to_bag(seq, dir / "a.bag", {});
  BagReader reader(dir / "a.bag");
  EXPECT_EQ(reader.topic(), kDefaultTopic);
  StampedScan scan;
  ASSERT_TRUE(reader.next(scan));
  ASSERT_TRUE(reader.next(scan));
  EXPECT_NEAR(scan.stamp, 0.1, 1e-9);
  EXPECT_EQ(scan.frame_id, kDefaultFrame);
  EXPECT_FALSE(reader.next(scan));
}

TEST(Bag, BadBagsAreOneLineErrorsNamingTheBag) {
  TempDir dir;
  EXPECT_ERROR_MENTIONS(BagReader(dir / "missing.bag"), "missing.bag", "no such file");
  test::write_bytes(dir / "text.bag", "this is not a bag\n");
  EXPECT_ERROR_MENTIONS(BagReader(dir / "text.bag"), "text.bag", "not a readable ROS bag");
  // Two cloud topics and a string topic.
  {
    rosbag::Bag bag(dir.path().string() + "/mixed.bag", rosbag::bagmode::Write);
    bag.write("/a", ::ros::Time(1), to_cloud(kCloud, 1, "v"));
    bag.write("/b", ::ros::Time(1), to_cloud(kCloud, 1, "v"));
    std_msgs::String text;
    text.data = "hello";
    bag.write("/chatter", ::ros::Time(1), text);
  }
  EXPECT_ERROR_MENTIONS(BagReader(dir / "mixed.bag"), "mixed.bag", "several sensor_msgs/PointCloud2 topics (/a, /b)", "--topic");
  EXPECT_ERROR_MENTIONS(BagReader(dir / "mixed.bag", "/c"), "mixed.bag", "no topic /c", "/chatter (std_msgs/String)");
  EXPECT_ERROR_MENTIONS(BagReader(dir / "mixed.bag", "/chatter"), "topic /chatter holds std_msgs/String");
  EXPECT_EQ(BagReader(dir / "mixed.bag", "/b").size(), 1u);
  {
    rosbag::Bag bag(dir.path().string() + "/strings.bag", rosbag::bagmode::Write);
    std_msgs::String text;
    bag.write("/chatter", ::ros::Time(1), text);
  }
  EXPECT_ERROR_MENTIONS(BagReader(dir / "strings.bag"), "strings.bag", "has no sensor_msgs/PointCloud2 topic");
  // A real bag cut in half: rosbag finds no index.
  const auto seq = real_sequence(dir, 2);
  sequence_to_bag(seq, dir / "whole.bag", {});
  const std::string whole = read_file(dir / "whole.bag");
  test::write_bytes(dir / "cut.bag", whole.substr(0, whole.size() / 2));
  EXPECT_ERROR_MENTIONS(BagReader(dir / "cut.bag"), "cut.bag", "not a readable ROS bag");
  // A partial message: a cloud whose data is shorter than its points.
  {
    auto partial = to_cloud(kCloud, 1, "v");
    partial.data.resize(20);
    rosbag::Bag bag(dir.path().string() + "/partial.bag", rosbag::bagmode::Write);
    bag.write("/p", ::ros::Time(1), to_cloud(kCloud, 1, "v"));
    bag.write("/p", ::ros::Time(2), partial);
  }
  BagReader partial(dir / "partial.bag");
  StampedScan scan;
  EXPECT_TRUE(partial.next(scan));
  EXPECT_ERROR_MENTIONS(partial.next(scan), "partial.bag", "message 1 on /p", "partial message");
}

TEST(Bag, AFailedConversionLeavesNoBagNorTemporary) {
  TempDir dir;
  const auto seq = real_sequence(dir, 2);
  test::write_bytes(seq / "velodyne" / "000001.bin", std::string(17, '\0'));  // misaligned
  EXPECT_ERROR_MENTIONS(sequence_to_bag(seq, dir / "out.bag", {}), "000001.bin", "multiple of 16");
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) EXPECT_EQ(entry.path().filename(), "seq");
  data::write_times(seq / "times.txt", {0.0});
  EXPECT_ERROR_MENTIONS(sequence_to_bag(seq, dir / "out.bag", {}), "times.txt", "1 times for 2 scans");
  EXPECT_FALSE(std::filesystem::exists(dir / "out.bag"));
  EXPECT_ERROR_MENTIONS(bag_to_sequence(dir / "missing.bag", dir / "back", {}), "missing.bag", "no such file");
  EXPECT_FALSE(std::filesystem::exists(dir / "back"));
}

}  // namespace
}  // namespace glidr::ros_io
