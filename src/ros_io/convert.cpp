#include "ros_io/convert.hpp"

#include <unistd.h>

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

std::size_t sequence_to_bag(const std::filesystem::path& sequence, const std::filesystem::path& bag,
                            const BagOptions& options) {
  const auto files = data::open_sequence(sequence);
  std::vector<double> times;
  if (!files.times.empty()) {
    times = data::read_times(files.times);
    if (times.size() != files.frames()) {
      fail(files.times, std::to_string(times.size()) + " times for " + std::to_string(files.frames()) + " scans");
    }
  }
  std::vector<std::int64_t> stamps;  // KITTI's 10 Hz where there are no times
  for (std::size_t i = 0; i < files.frames(); ++i)
    stamps.push_back(times.empty() ? std::int64_t(i) * 100000000
                                   : naming(files.times, [&] { return stamp_ns(times[i]); }));
  BagWriter writer(bag);
  Progress progress("convert", files.frames());
  for (std::size_t i = 0; i < files.frames(); ++i) {
    StampedScan scan{stamps[i], options.frame_id.empty() ? kDefaultFrame : options.frame_id,
                     data::read_scan(files.scans[i])};
    writer.write(options.topic.empty() ? kDefaultTopic : options.topic, scan);
    progress.update(i + 1);
  }
  progress.finish();
  writer.commit();
  return files.frames();
}

std::size_t bag_to_sequence(const std::filesystem::path& bag, const std::filesystem::path& out,
                            const BagOptions& options) {
  BagReader reader(bag, options.topic);
  std::error_code ec;
  auto sequence = std::filesystem::absolute(out, ec).lexically_normal();  // "seq/" and "./seq" name seq
  if (sequence.filename().empty()) sequence = sequence.parent_path();
  if (ec || sequence == sequence.root_path()) fail_io(out, "is no folder to write a sequence into");
  if (std::filesystem::exists(sequence, ec) && !std::filesystem::is_empty(sequence, ec))
    fail_io(sequence, "exists and is not empty");
  // Written beside, and renamed into place whole: a bag that fails half way leaves no shorter sequence.
  const auto parent = sequence.has_parent_path() ? sequence.parent_path() : std::filesystem::path(".");
  const auto temporary = parent / ("." + sequence.filename().string() + ".tmp-" + std::to_string(::getpid()));
  struct Remove {
    std::filesystem::path path;
    ~Remove() {
      std::error_code ignored;
      if (!path.empty()) std::filesystem::remove_all(path, ignored);
    }
  } cleanup{temporary};
  std::filesystem::remove_all(temporary, ec);  // a temporary a killed run of this pid left
  std::filesystem::create_directories(temporary / "velodyne", ec);
  if (ec || !std::filesystem::is_directory(temporary / "velodyne")) fail_io(sequence, "cannot create: " + ec.message());
  std::vector<std::int64_t> stamps;
  Progress progress("convert", reader.size());
  StampedScan scan;
  while (reader.next(scan)) {
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.bin", stamps.size());
    data::write_bin(temporary / "velodyne" / name, scan.points);
    stamps.push_back(scan.stamp_ns);
    progress.update(stamps.size());
  }
  progress.finish();
  write_stamps(temporary / "times.txt", stamps);
  std::filesystem::rename(temporary, sequence, ec);
  if (ec) fail_io(sequence, "cannot put in place: " + ec.message());
  cleanup.path.clear();
  return stamps.size();
}

}  // namespace glidr::ros_io
