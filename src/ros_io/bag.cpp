#include "ros_io/bag.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <map>
#include <optional>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "ros_io/point_cloud.hpp"

namespace glidr::ros_io {
namespace {

constexpr const char* kCloudType = "sensor_msgs/PointCloud2";

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

bool is_bag(const std::filesystem::path& path) { return path.extension() == ".bag"; }

struct BagReader::State {
  std::filesystem::path path;
  std::string topic;
  rosbag::Bag bag;
  std::optional<rosbag::View> view;
  rosbag::View::iterator at;
  std::size_t size = 0, index = 0;
};

BagReader::BagReader(const std::filesystem::path& path, const std::string& topic) : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.path = path;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail_io(path, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) fail_io(path, "not a regular file");
  try {
    s.bag.open(path.string(), rosbag::bagmode::Read);
    std::map<std::string, std::string> types;  // topic -> message type
    rosbag::View all(s.bag);
    for (const auto* connection : all.getConnections()) types[connection->topic] = connection->datatype;
    std::vector<std::string> clouds, names;
    for (const auto& [name, type] : types) {
      names.push_back(name + " (" + type + ")");
      if (type == kCloudType) clouds.push_back(name);
    }
    if (topic.empty()) {
      if (clouds.empty()) fail(path, "has no " + std::string(kCloudType) + " topic" + (names.empty() ? "" : " (topics: " + joined(names) + ")"));
      if (clouds.size() > 1) fail(path, "has several " + std::string(kCloudType) + " topics (" + joined(clouds) + "): choose one with --topic");
      s.topic = clouds.front();
    } else {
      const auto found = types.find(topic);
      if (found == types.end()) fail(path, "has no topic " + topic + (names.empty() ? "" : " (topics: " + joined(names) + ")"));
      if (found->second != kCloudType) fail(path, "topic " + topic + " holds " + found->second + ", not " + kCloudType);
      s.topic = topic;
    }
    s.view.emplace(s.bag, rosbag::TopicQuery(s.topic));
    s.size = s.view->size();
    s.at = s.view->begin();
  } catch (const ::ros::Exception& e) {  // rosbag's BagException and its kinds, a bad message header
    fail(path, std::string("not a readable ROS bag (") + e.what() + ")");
  }
}

BagReader::~BagReader() = default;

std::size_t BagReader::size() const { return state_->size; }
const std::string& BagReader::topic() const { return state_->topic; }

bool BagReader::next(StampedScan& scan) {
  State& s = *state_;
  const std::string where = "message " + std::to_string(s.index) + " on " + s.topic;
  try {
    if (s.at == s.view->end()) return false;
    const auto cloud = s.at->instantiate<sensor_msgs::PointCloud2>();
    if (!cloud) fail(s.path, where + " is not a " + kCloudType);
    scan.stamp = cloud->header.stamp.toSec();
    scan.frame_id = cloud->header.frame_id;
    scan.points = naming(s.path, [&] {
      try {
        return from_cloud(*cloud);
      } catch (const Error& e) {
        throw Error(where + ": " + e.what());
      }
    });
    ++s.at;
    ++s.index;
    return true;
  } catch (const ::ros::Exception& e) {
    fail(s.path, where + " cannot be read (" + e.what() + ")");
  }
}

struct BagWriter::State {
  std::filesystem::path path;
  AtomicPath file;
  rosbag::Bag bag;
  explicit State(const std::filesystem::path& p) : path(p), file(p) {}
};

BagWriter::BagWriter(const std::filesystem::path& path) : state_(std::make_unique<State>(path)) {
  try {
    state_->bag.open(state_->file.temporary().string(), rosbag::bagmode::Write);
  } catch (const ::ros::Exception& e) {
    fail_io(path, std::string("cannot write (") + e.what() + ")");
  }
}

BagWriter::~BagWriter() {
  try {
    state_->bag.close();
  } catch (...) {  // the temporary goes with the AtomicPath either way
  }
}

void BagWriter::write(const std::string& topic, const StampedScan& scan, const std::vector<std::uint32_t>* labels) {
  const auto cloud = to_cloud(scan.points, scan.stamp, scan.frame_id, labels);
  try {
    // A stamp of 0 (a scan without one) is not a valid bag time: such messages are recorded at 1 ns.
    state_->bag.write(topic, cloud.header.stamp.isZero() ? ::ros::Time(0, 1) : cloud.header.stamp, cloud);
  } catch (const ::ros::Exception& e) {
    fail_io(state_->path, std::string("write failed (") + e.what() + ")");
  }
}

void BagWriter::commit() {
  try {
    state_->bag.close();
  } catch (const ::ros::Exception& e) {
    fail_io(state_->path, std::string("write failed (") + e.what() + ")");
  }
  state_->file.commit();
}

}  // namespace glidr::ros_io
