// libFuzzer driver for one file parser, chosen at compile time by GLIDR_FUZZ_PARSER (see
// fuzz/CMakeLists.txt). The parsers read paths, so each input is written to a scratch file first.
// A parser may only return or throw glidr::Error; anything else (a crash, a sanitizer report,
// another exception) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/error.hpp"
#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "data/pcd.hpp"
#include "data/ply.hpp"
#include "core/atomic_file.hpp"
#include "ros_io/bag_check.hpp"
#include "ros_io/point_cloud.hpp"

namespace {

const std::filesystem::path& scratch() {
  static const auto path = std::filesystem::temp_directory_path() / ("glidr-fuzz-" + std::to_string(::getpid()));
  return path;
}

void parse(const std::filesystem::path& path) {
  using namespace glidr::data;
  const std::string parser = GLIDR_FUZZ_PARSER;
  if (parser == "bin") read_bin(path);
  if (parser == "label") read_labels(path);
  if (parser == "npy") read_npy(path).to_float32();
  if (parser == "poses") read_poses(path);
  if (parser == "calib") read_calib(path);
  if (parser == "times") read_times(path);
  if (parser == "ply") read_ply(path);
  if (parser == "pcd") read_pcd(path);
  // A bag's record structure, as BagReader checks it before rosbag reads the file (rosbag itself
  // is run on bad bags by the unit tests: it loads its encryption plugins for every bag it opens,
  // too slow a run for a fuzzer), and a PointCloud2 message's bytes as BagReader parses them.
  if (parser == "bag") glidr::ros_io::check_bag_file(path);
  if (parser == "cloud") {
    const std::string bytes = glidr::read_file(path);
    glidr::ros_io::from_cloud(glidr::ros_io::parse_cloud(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(scratch().c_str(), "wb");
  if (!f) return 0;
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    parse(scratch());
  } catch (const glidr::Error&) {
    // the one-line error a user sees: fine
  }
  return 0;
}
