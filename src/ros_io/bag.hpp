#pragma once
// ROS 1 bags of sensor_msgs/PointCloud2: one scan a message, read in the bag's time order and
// written atomically (a failed run leaves no half-written bag). No ROS header here, so that the
// runners over bags need none.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/points.hpp"

namespace glidr::ros_io {

/// One scan of a bag, or for a bag.
struct StampedScan {
  std::int64_t stamp_ns = 0;  // the message header's stamp, ns since the epoch (exact)
  std::string frame_id;       // the sensor's frame
  Scan points;
};

/// The PointCloud2 messages of one topic of a bag.
class BagReader {
 public:
  /// Opens `path` and picks `topic`, or with an empty `topic` the bag's only PointCloud2 topic.
  /// Fails with one line naming the bag: a missing or unreadable file, not a bag or a truncated
  /// one (bag_check.hpp), no PointCloud2 topic, several and no `topic` (naming them), a `topic`
  /// that is not there (naming those that are), not of PointCloud2 or without a message.
  explicit BagReader(const std::filesystem::path& path, const std::string& topic = "");
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  std::size_t size() const;  // messages on the topic
  const std::string& topic() const;
  /// The next message's scan (false after the last). A message whose cloud cannot be read fails
  /// naming the bag, the message's index and the problem.
  bool next(StampedScan& scan);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// A bag being written: messages on any number of topics, the bag at `path` only on commit().
class BagWriter {
 public:
  explicit BagWriter(const std::filesystem::path& path);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// A PointCloud2 of float32 x, y, z, intensity; with `labels` (one per point), and a uint32
  /// `label` field.
  void write(const std::string& topic, const StampedScan& scan, const std::vector<std::uint32_t>* labels = nullptr);
  /// Closes the bag and puts it in place; throws Error naming the bag when it cannot.
  void commit();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Seconds (a times.txt line) as a bag stamp, to the nearest ns of the double (an epoch time's
/// double holds it to about 0.1 us); throws Error outside the stamps a bag can hold (0 to 2^32 s).
std::int64_t stamp_ns(double seconds);

/// A times.txt of bag stamps, one a line in seconds with all 9 decimals (a double's 17 digits
/// would not keep the ns of an epoch stamp), atomically.
void write_stamps(const std::filesystem::path& path, const std::vector<std::int64_t>& stamps_ns);

/// True for a path the bag readers take (".bag").
bool is_bag(const std::filesystem::path& path);

/// The default topic of bags this project writes from scans: "/velodyne_points", frame "velodyne".
inline const char* kDefaultTopic = "/velodyne_points";
inline const char* kDefaultFrame = "velodyne";

}  // namespace glidr::ros_io
