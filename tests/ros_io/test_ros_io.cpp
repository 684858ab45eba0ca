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

const Scan kCloud = {
    {1.5f, -2.f, 0.25f, 0.5f}, {-40.f, 3.f, -1.75f, 0.f}, {std::numeric_limits<float>::quiet_NaN(), 0.f, 1.f, 1.f}};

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
  c.fields = {field("intensity", 0, Field::UINT16), field("x", 8, Field::FLOAT64), field("y", 16, Field::FLOAT64),
              field("z", 24, Field::FLOAT64)};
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
  const std::int64_t epoch_ns = 1317384506123456789;  // a KITTI raw stamp: ns a double of seconds would lose
  const auto cloud = to_cloud(kCloud, epoch_ns, "velodyne", &labels);
  EXPECT_EQ(cloud.header.frame_id, "velodyne");
  EXPECT_EQ(cloud.header.stamp.toNSec(), std::uint64_t(epoch_ns));
  EXPECT_EQ(cloud.point_step, 20u);
  EXPECT_FALSE(cloud.is_dense);  // a NaN point
  const Scan back = from_cloud(cloud);
  ASSERT_EQ(back.size(), kCloud.size());
  EXPECT_EQ(std::memcmp(back.data(), kCloud.data(), kCloud.size() * sizeof(PointXYZI)), 0);  // NaN's bits too
  EXPECT_TRUE(std::isnan(back[2].x));
  EXPECT_EQ(cloud_labels(cloud), labels);
  EXPECT_ERROR_MENTIONS(cloud_labels(to_cloud(kCloud, 0, "v")), "no uint32 label field");
  const std::vector<std::uint32_t> short_labels = {9};
  EXPECT_ERROR_MENTIONS(to_cloud(kCloud, 0, "v", &short_labels), "1 labels for 3 points");
}

TEST(PointCloud, FieldsInAnyOrderTypeAndPaddingRead) {
  const Scan four = {
      {1.f, 2.f, 3.f, 7.f}, {4.f, 5.f, 6.f, 300.f}, {-1.f, -2.f, -3.f, 0.f}, {0.5f, 0.25f, 0.125f, 65535.f}};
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
  for (std::size_t i = 0; i < frames; ++i)
    std::filesystem::copy_file(source.scans[i], seq / "velodyne" / source.scans[i].filename());
  return seq;
}

TEST(Bag, RealSequenceToBagAndBackIsBitForBit) {
  TempDir dir;
  const auto seq = real_sequence(dir, 3);
  test::write_bytes(seq / "times.txt",
                    "1317384506.123456\n1317384506.226\n1317384506.329\n");  // epoch stamps, as KITTI raw's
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
  const std::string written = read_file(back.times);
  EXPECT_EQ(written.substr(0, 17), "1317384506.123456")
      << written;                                 // to the us (a double of epoch seconds holds 0.1 us)
  EXPECT_EQ(written.find('\n'), 20u) << written;  // with all 9 decimals
  EXPECT_NEAR(times[1], 1317384506.226, 1e-6);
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
  EXPECT_EQ(scan.stamp_ns, 100000000);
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
  EXPECT_ERROR_MENTIONS(BagReader(dir / "mixed.bag"), "mixed.bag", "several sensor_msgs/PointCloud2 topics (/a, /b)",
                        "--topic");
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

TEST(PointCloud, ParsedFromItsSerialisationWithEveryLengthChecked) {
  const auto cloud = to_cloud(kCloud, 4250000000, "velodyne");
  std::vector<std::uint8_t> bytes(::ros::serialization::serializationLength(cloud));
  ::ros::serialization::OStream stream(bytes.data(), std::uint32_t(bytes.size()));
  ::ros::serialization::serialize(stream, cloud);
  const auto parsed = parse_cloud(bytes.data(), bytes.size());
  EXPECT_EQ(parsed.header.frame_id, "velodyne");
  EXPECT_EQ(parsed.header.stamp, cloud.header.stamp);
  EXPECT_EQ(parsed.fields.size(), 4u);
  EXPECT_EQ(parsed.fields[3].name, "intensity");
  EXPECT_EQ(parsed.data, cloud.data);
  EXPECT_EQ(parsed.point_step, 16u);
  // The data's length, 4 bytes before its bytes and the is_dense flag, claims 4 GB: refused
  // without allocating them.
  auto huge = bytes;
  const std::size_t length_at = huge.size() - 1 - cloud.data.size() - 4;
  const std::uint32_t claim = 0xFFFFFFF0u;
  std::memcpy(huge.data() + length_at, &claim, 4);
  EXPECT_ERROR_MENTIONS(parse_cloud(huge.data(), huge.size()), "cut short", "4294967280 bytes wanted");
  EXPECT_ERROR_MENTIONS(parse_cloud(bytes.data(), bytes.size() - 1), "cut short");
  bytes.push_back(0);
  EXPECT_ERROR_MENTIONS(parse_cloud(bytes.data(), bytes.size()), "1 bytes after its end");
}

/// `bag` with the 4 or 8 bytes of the first field `name` replaced by `value` (a field follows its
/// 4-byte length, whose last byte is 0: "count" is then not "chunk_count").
std::string with_field(std::string bag, const std::string& name, std::uint64_t value, std::size_t size) {
  const std::size_t at = bag.find(std::string(1, '\0') + name + "=");
  EXPECT_NE(at, std::string::npos) << name;
  std::memcpy(bag.data() + at + name.size() + 2, &value, size);
  return bag;
}

TEST(Bag, LengthsAndCountsBeyondTheFileAreRefusedBeforeRosbagReadsThem) {
  TempDir dir;
  sequence_to_bag(real_sequence(dir, 2), dir / "real.bag", {});
  const std::string real = read_file(dir / "real.bag");
  auto refused = [&](const std::string& name, const std::string& bytes, const std::string& problem) {
    test::write_bytes(dir / name, bytes);
    EXPECT_ERROR_MENTIONS(BagReader(dir / name), std::string(name), std::string("not a readable ROS bag"), problem);
  };
  refused("chunk-size.bag", with_field(real, "size", 0xFFFFFFF0u, 4), "claims 4294967280 bytes");
  refused("index-pos.bag", with_field(real, "index_pos", real.size() - 7, 8), "index position is no record");
  refused("unindexed.bag", with_field(real, "index_pos", 0, 8), "no index");
  refused("conn-count.bag", with_field(real, "conn_count", 9, 4), "counts 9 connections");
  refused("chunk-count.bag", with_field(real, "chunk_count", 100000, 4), "100000 chunks");
  refused("index-count.bag", with_field(real, "count", 1u << 30, 4), "does not hold its count");
  std::string header_len = real;
  const std::uint32_t huge = 0x7FFFFFFF;
  std::memcpy(header_len.data() + 13, &huge, 4);  // the bag header record's header length
  refused("header-len.bag", header_len, "claims 2147483647 bytes");
  refused("magic.bag", "#ROSBAG V1.2\n" + real.substr(13), "no '#ROSBAG V2.0' line");
  // An index entry pointing into the middle of a message (rosbag would read from there): the top
  // level's records walked here by their lengths to the first index record, whose first entry's
  // offset (after its 8-byte time) is moved.
  std::string entry = real;
  for (std::size_t at = 13; at + 8 < entry.size();) {
    std::uint32_t header_len = 0, data_len = 0;
    std::memcpy(&header_len, entry.data() + at, 4);
    std::memcpy(&data_len, entry.data() + at + 4 + header_len, 4);
    const std::size_t data = at + 8 + header_len;
    if (entry.substr(at + 4, header_len).find(std::string("op=\x04", 4)) != std::string::npos) {
      std::uint32_t offset = 0;
      std::memcpy(&offset, entry.data() + data + 8, 4);
      offset += 3;
      std::memcpy(entry.data() + data + 8, &offset, 4);
      break;
    }
    at = data + data_len;
  }
  ASSERT_NE(entry, real) << "no index record found";
  refused("entry.bag", entry, "points at no message of its chunk");
  EXPECT_EQ(BagReader(dir / "real.bag").size(), 2u);  // the checks pass a real bag
}

TEST(Bag, CompressedChunksAreCheckedAndReadAlike) {
  TempDir dir;
  const auto seq = real_sequence(dir, 2);
  const auto scans = data::open_sequence(seq);
  for (const auto compression : {rosbag::compression::LZ4, rosbag::compression::BZ2}) {
    const auto path = dir / (compression == rosbag::compression::LZ4 ? "lz4.bag" : "bz2.bag");
    {
      rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
      bag.setCompression(compression);
      for (std::size_t i = 0; i < 2; ++i)
        bag.write("/points", ::ros::Time(1 + i),
                  to_cloud(data::read_bin(scans.scans[i]), std::int64_t(1 + i) * 1000000000, "v"));
    }
    BagReader reader(path);
    StampedScan scan;
    for (std::size_t i = 0; i < 2; ++i) {
      ASSERT_TRUE(reader.next(scan)) << path;
      EXPECT_EQ(read_file(scans.scans[i]),
                std::string(reinterpret_cast<const char*>(scan.points.data()), scan.points.size() * 16))
          << path;
    }
    // A compressed chunk that claims more than it unpacks to.
    std::string bytes = read_file(path);
    const std::size_t at = bytes.find(std::string(1, '\0') + "size=");
    ASSERT_NE(at, std::string::npos);
    std::uint32_t size = 0;
    std::memcpy(&size, bytes.data() + at + 6, 4);
    size += 100;
    std::memcpy(bytes.data() + at + 6, &size, 4);
    test::write_bytes(dir / "wrong-size.bag", bytes);
    EXPECT_ERROR_MENTIONS(BagReader(dir / "wrong-size.bag"), std::string("wrong-size.bag"),
                          std::string("does not decompress to its size"));
  }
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
  // A bag whose second message is cut short: no shorter sequence is left, no temporary either.
  {
    auto partial = to_cloud(kCloud, 2, "v");
    partial.data.resize(20);
    rosbag::Bag bag(dir.path().string() + "/partial.bag", rosbag::bagmode::Write);
    bag.write("/p", ::ros::Time(1), to_cloud(kCloud, 1, "v"));
    bag.write("/p", ::ros::Time(2), partial);
  }
  EXPECT_ERROR_MENTIONS(bag_to_sequence(dir / "partial.bag", dir / "back", {}), "partial.bag", "message 1");
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().filename().string().find("back"), std::string::npos);
  data::write_times(seq / "times.txt", {0.0, -1.0});
  EXPECT_ERROR_MENTIONS(sequence_to_bag(seq, dir / "out.bag", {}), "times.txt", "no bag stamp");
}

}  // namespace
}  // namespace glidr::ros_io
