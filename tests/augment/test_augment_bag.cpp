// glidr augment over ROS bags, as the ROS users run it: ten real KITTI frames and a partial scan
// (the first 60 % of a real frame: 36 of its 64 lasers) through a bag, bag to bag, against the
// same frames as a sequence folder. The partial scan is projected by elevation in both, the run
// goes on, and every message matches the folder run's files.
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <cstring>

#include "augment/augmenter.hpp"
#include "augment/default_model.hpp"
#include "augment/runner.hpp"
#include "core/atomic_file.hpp"
#include "data/kitti.hpp"
#include "data/sequence.hpp"
#include "ros_io/bag.hpp"
#include "ros_io/convert.hpp"
#include "ros_io/point_cloud.hpp"
#include "test_util.hpp"

namespace glidr::augment {
namespace {

/// The clouds of one topic of a bag, in order.
std::vector<sensor_msgs::PointCloud2> clouds(const std::filesystem::path& bag_path, const std::string& topic) {
  rosbag::Bag bag(bag_path.string(), rosbag::bagmode::Read);
  std::vector<sensor_msgs::PointCloud2> out;
  for (const auto& m : rosbag::View(bag, rosbag::TopicQuery(topic)))
    out.push_back(*m.instantiate<sensor_msgs::PointCloud2>());
  return out;
}

std::filesystem::path real_frames_and_a_partial_scan(const test::TempDir& dir) {
  const auto source = data::open_sequence(test::kitti_frames());
  const auto seq = dir / "seq";
  std::filesystem::create_directories(seq / "velodyne");
  for (std::size_t i = 0; i < 10; ++i)
    std::filesystem::copy_file(source.scans[i], seq / "velodyne" / source.scans[i].filename());
  Scan partial = data::read_bin(source.scans[10]);
  partial.resize(partial.size() * 6 / 10);  // a scan cut short: its first lasers only
  data::write_bin(seq / "velodyne" / "000010.bin", partial);
  return seq;
}

TEST(AugmentBag, BagToBagGivesAMessageEachPerScanEqualToTheFolderRun) {
  test::TempDir dir;
  const auto seq = real_frames_and_a_partial_scan(dir);
  ros_io::sequence_to_bag(seq, dir / "scans.bag", {});
  Augmenter augmenter(default_model(), {});
  RunOptions folder;
  folder.in = seq;
  folder.out = dir / "folder";
  const auto folder_totals = run(augmenter, folder);
  RunOptions bag = folder;
  bag.in = dir / "scans.bag";
  bag.out = dir / "out.bag";
  const auto bag_totals = run(augmenter, bag);
  EXPECT_EQ(folder_totals.frames, 11u);
  EXPECT_EQ(bag_totals.frames, 11u);
  EXPECT_EQ(folder_totals.frames_by_elevation, 1u);  // the partial scan, and it did not end the run
  EXPECT_EQ(bag_totals.frames_by_elevation, 1u);
  EXPECT_EQ(to_json(bag_totals, bag, 1.f)["frames_by_elevation"], 1);

  const auto statics = clouds(bag.out, kStaticTopic), masks = clouds(bag.out, kMaskTopic);
  ASSERT_EQ(statics.size(), 11u);
  ASSERT_EQ(masks.size(), 11u);
  const auto inputs = data::open_sequence(seq), outputs = data::open_sequence(folder.out);
  std::size_t dynamic = 0;
  for (std::size_t i = 0; i < 11; ++i) {
    const auto labels = data::read_labels(outputs.labels[i]);
    EXPECT_EQ(ros_io::cloud_labels(masks[i]), labels) << i;
    const Scan input = data::read_bin(inputs.scans[i]), mask_points = ros_io::from_cloud(masks[i]);
    ASSERT_EQ(mask_points.size(), input.size());
    EXPECT_EQ(std::memcmp(mask_points.data(), input.data(), input.size() * sizeof(PointXYZI)), 0) << i;
    const Scan slam = data::read_bin(outputs.scans[i]), static_points = ros_io::from_cloud(statics[i]);
    ASSERT_EQ(static_points.size(), slam.size()) << i;
    EXPECT_EQ(std::memcmp(static_points.data(), slam.data(), slam.size() * sizeof(PointXYZI)), 0) << i;
    EXPECT_NEAR(masks[i].header.stamp.toSec(), 0.1 * double(i), 1e-9);  // no times.txt: 10 Hz
    EXPECT_EQ(statics[i].header.stamp, masks[i].header.stamp);
    EXPECT_EQ(masks[i].header.frame_id, ros_io::kDefaultFrame);
    for (auto l : labels) dynamic += l == ros_io::kDynamicLabel;
  }
  EXPECT_EQ(dynamic, bag_totals.dynamic);
  EXPECT_GT(dynamic, 0u);  // parked cars: a mask that could differ
}

TEST(AugmentBag, ABagToAFolderHasItsStampsAndAFailedRunWritesNoBag) {
  test::TempDir dir;
  const auto seq = real_frames_and_a_partial_scan(dir);
  data::write_times(seq / "times.txt", {0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.03});
  ros_io::sequence_to_bag(seq, dir / "scans.bag", {});
  Augmenter augmenter(default_model(), {});
  RunOptions options;
  options.in = dir / "scans.bag";
  options.out = dir / "folder";
  options.max_frames = 11;
  run(augmenter, options);
  EXPECT_EQ(data::read_times(dir / "folder" / "times.txt").back(), 1.03);
  EXPECT_EQ(data::open_sequence(dir / "folder").frames(), 11u);
  // A sequence augmented in part is a sequence again: its times cut to the frames augmented.
  options.in = seq;
  options.out = dir / "part";
  options.max_frames = 4;
  run(augmenter, options);
  EXPECT_EQ(data::read_times(dir / "part" / "times.txt"), (std::vector<double>{0, 0.1, 0.2, 0.3}));
  EXPECT_EQ(data::open_sequence(dir / "part").frames(), 4u);
  options.max_frames = 11;
  // An empty scan in the middle: the run fails naming its message, and no bag is left.
  data::write_bin(seq / "velodyne" / "000005.bin", {});
  ros_io::sequence_to_bag(seq, dir / "bad.bag", {});
  options.in = dir / "bad.bag";
  options.out = dir / "out.bag";
  EXPECT_ERROR_MENTIONS(run(augmenter, options), "bad.bag message 5", "empty scan");
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_NE(entry.path().filename().string().rfind(".out.bag", 0), 0u);
  EXPECT_FALSE(std::filesystem::exists(dir / "out.bag"));
  options.png = true;
  EXPECT_ERROR_MENTIONS(run(augmenter, options), "out.bag", "no png/");
}

}  // namespace
}  // namespace glidr::augment
