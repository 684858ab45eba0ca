#include "data/sequence.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace glidr::data {
namespace {
std::vector<std::filesystem::path> files_with_extension(const std::filesystem::path& dir, const std::string& ext) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ext) files.push_back(entry.path());
  }
  if (ec) fail(dir, "cannot list: " + ec.message());
  std::sort(files.begin(), files.end());
  return files;
}
}  // namespace

bool is_sequence_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::filesystem::is_directory(dir / "velodyne", ec);
}

SequenceFiles open_sequence(const std::filesystem::path& dir, const std::filesystem::path& scan_subdir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) fail_io(dir, "no such sequence folder");
  const auto scan_dir = dir / scan_subdir;
  if (!std::filesystem::is_directory(scan_dir, ec)) fail_io(scan_dir, "no such scan folder");
  SequenceFiles seq;
  seq.dir = dir;
  seq.scans = files_with_extension(scan_dir, ".bin");
  if (seq.scans.empty()) seq.scans = files_with_extension(scan_dir, ".pcd");
  if (seq.scans.empty()) fail(scan_dir, "holds no .bin or .pcd scans");

  const auto label_dir = scan_dir.parent_path() / "labels";
  if (std::filesystem::is_directory(label_dir, ec)) {
    seq.labels = files_with_extension(label_dir, ".label");
    if (seq.labels.size() != seq.scans.size()) {
      fail(label_dir,
           std::to_string(seq.labels.size()) + " label files for " + std::to_string(seq.scans.size()) + " scans");
    }
    for (std::size_t i = 0; i < seq.scans.size(); ++i) {
      if (seq.labels[i].stem() != seq.scans[i].stem()) {
        fail(seq.labels[i], "does not pair with scan " + seq.scans[i].filename().string());
      }
    }
  }
  for (auto [member, name] :
       {std::pair{&seq.poses, "poses.txt"}, {&seq.calib, "calib.txt"}, {&seq.times, "times.txt"}}) {
    if (std::filesystem::is_regular_file(dir / name, ec)) *member = dir / name;
  }
  return seq;
}

std::filesystem::path sibling_labels(const std::filesystem::path& scan) {
  const auto labels = scan.parent_path().parent_path() / "labels" / (scan.stem().string() + ".label");
  std::error_code ec;
  return std::filesystem::is_regular_file(labels, ec) ? labels : std::filesystem::path();
}

}  // namespace glidr::data
