#include "ros_io/convert.hpp"

#include <cstdio>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "data/kitti.hpp"
#include "data/pcd.hpp"
#include "data/sequence.hpp"
#include "ros_io/bag.hpp"

namespace glidr::ros_io {

std::size_t sequence_to_bag(const std::filesystem::path& sequence, const std::filesystem::path& bag, const BagOptions& options) {
  const auto files = data::open_sequence(sequence);
  std::vector<double> times;
  if (!files.times.empty()) {
    times = data::read_times(files.times);
    if (times.size() != files.frames()) {
      fail(files.times, std::to_string(times.size()) + " times for " + std::to_string(files.frames()) + " scans");
    }
  }
  for (double t : times)
    if (!(t >= 0 && t < 4e9)) fail(files.times, "a time outside 0 to 4e9 s is no bag time");
  BagWriter writer(bag);
  Progress progress("convert", files.frames());
  for (std::size_t i = 0; i < files.frames(); ++i) {
    StampedScan scan{times.empty() ? 0.1 * double(i) : times[i], options.frame_id.empty() ? kDefaultFrame : options.frame_id,
                     data::read_scan(files.scans[i])};
    writer.write(options.topic.empty() ? kDefaultTopic : options.topic, scan);
    progress.update(i + 1);
  }
  progress.finish();
  writer.commit();
  return files.frames();
}

std::size_t bag_to_sequence(const std::filesystem::path& bag, const std::filesystem::path& sequence, const BagOptions& options) {
  BagReader reader(bag, options.topic);
  if (reader.size() == 0) fail(bag, "topic " + reader.topic() + " holds no message");
  OutputFolder out(sequence);
  std::filesystem::create_directories(sequence / "velodyne");
  std::vector<double> times;
  Progress progress("convert", reader.size());
  StampedScan scan;
  while (reader.next(scan)) {
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.bin", times.size());
    data::write_bin(sequence / "velodyne" / name, scan.points);
    times.push_back(scan.stamp);
    progress.update(times.size());
  }
  progress.finish();
  data::write_times(sequence / "times.txt", times);
  out.keep();
  return times.size();
}

}  // namespace glidr::ros_io
