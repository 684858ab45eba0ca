#include "ros_io/bag.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "ros_io/bag_check.hpp"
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

std::int64_t stamp_ns(double seconds) {
  if (!(seconds >= 0 && seconds < 4294967296.0))
    throw Error("time " + std::to_string(seconds) + " s is no bag stamp (0 to 2^32 s)");
  const double whole = std::floor(seconds);  // apart: seconds * 1e9 would round away ns a double holds
  return std::int64_t(whole) * 1000000000 + std::llround((seconds - whole) * 1e9);
}

void write_stamps(const std::filesystem::path& path, const std::vector<std::int64_t>& stamps_ns) {
  std::string text;
  char line[40];
  for (const auto ns : stamps_ns) {
    std::snprintf(line, sizeof line, "%lld.%09lld\n", static_cast<long long>(ns / 1000000000),
                  static_cast<long long>(ns % 1000000000));
    text += line;
  }
  write_text_atomically(path, text);
}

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
  check_bag_file(path);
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
      if (clouds.empty())
        fail(path, "has no " + std::string(kCloudType) + " topic" +
                       (names.empty() ? "" : " (topics: " + joined(names) + ")"));
      if (clouds.size() > 1)
        fail(path,
             "has several " + std::string(kCloudType) + " topics (" + joined(clouds) + "): choose one with --topic");
      s.topic = clouds.front();
    } else {
      const auto found = types.find(topic);
      if (found == types.end())
        fail(path, "has no topic " + topic + (names.empty() ? "" : " (topics: " + joined(names) + ")"));
      if (found->second != kCloudType) fail(path, "topic " + topic + " holds " + found->second + ", not " + kCloudType);
      s.topic = topic;
    }
    s.view.emplace(s.bag, rosbag::TopicQuery(s.topic));
    s.size = s.view->size();
    s.at = s.view->begin();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {  // rosbag's BagException and its kinds; ros::Time's range errors
    fail(path, std::string("not a readable ROS bag (") + e.what() + ")");
  }
  if (s.size == 0) fail(path, "topic " + s.topic + " holds no message");
}

BagReader::~BagReader() = default;

std::size_t BagReader::size() const { return state_->size; }
const std::string& BagReader::topic() const { return state_->topic; }

bool BagReader::next(StampedScan& scan) {
  State& s = *state_;
  const std::string where = "message " + std::to_string(s.index) + " on " + s.topic;
  try {
    if (s.at == s.view->end()) return false;
    if (s.at->getDataType() != kCloudType) fail(s.path, where + " is not a " + kCloudType);
    // The message's bytes, parsed by parse_cloud rather than ROS's deserialiser (which allocates
    // whatever a length in them claims).
    std::vector<std::uint8_t> bytes(s.at->size());
    ::ros::serialization::OStream stream(bytes.data(), std::uint32_t(bytes.size()));
    s.at->write(stream);
    scan.points = naming(s.path, [&] {
      try {
        const auto cloud = parse_cloud(bytes.data(), bytes.size());
        scan.stamp_ns = std::int64_t(cloud.header.stamp.toNSec());
        scan.frame_id = cloud.header.frame_id;
        return from_cloud(cloud);
      } catch (const Error& e) {
        throw Error(where + ": " + e.what());
      }
    });
    ++s.at;
    ++s.index;
    return true;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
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
  const auto cloud = to_cloud(scan.points, scan.stamp_ns, scan.frame_id, labels);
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
