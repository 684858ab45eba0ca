#pragma once
// The KITTI / SemanticKITTI sequence layout:
//   sequences/XX/velodyne/NNNNNN.bin   scans (or NNNNNN.pcd, where the folder holds no .bin)
//   sequences/XX/labels/NNNNNN.label   labels (optional; one per scan, same stems)
//   sequences/XX/poses.txt, calib.txt, times.txt (optional)
// and our simulator's static twins in sequences/XX/static/{velodyne,labels}/.
#include <filesystem>
#include <vector>

namespace glidr::data {

struct SequenceFiles {
  std::filesystem::path dir;
  std::vector<std::filesystem::path> scans;   // sorted by name
  std::vector<std::filesystem::path> labels;  // empty, or one per scan
  std::filesystem::path poses, calib, times;  // empty when absent

  std::size_t frames() const { return scans.size(); }
  bool has_labels() const { return !labels.empty(); }
};

/// Lists the sequence at `dir` (the folder holding velodyne/). `scan_subdir` picks another
/// scan folder, e.g. "static/velodyne"; labels are then read from the sibling "labels" folder.
/// Fails when the folder has no scans, or when labels exist but do not pair one-to-one with the
/// scans (a count mismatch or a different stem).
SequenceFiles open_sequence(const std::filesystem::path& dir, const std::filesystem::path& scan_subdir = "velodyne");

/// A lone scan's labels: SEQ/velodyne/X.bin's SEQ/labels/X.label, or empty where there is none.
std::filesystem::path sibling_labels(const std::filesystem::path& scan);

/// True when `dir` looks like a sequence folder (has a velodyne/ subfolder).
bool is_sequence_dir(const std::filesystem::path& dir);

}  // namespace glidr::data
