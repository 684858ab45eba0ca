#pragma once
// Augmentation of whole inputs, what `glidr augment` (and any other front end) runs: a sequence
// folder or one .bin scan frame by frame, or a stack of range images, with every output written
// and the frames' figures added up. The loader's quirks live here: a sequence's poses, calib and
// times are copied (so that the output is a sequence again), a lone scan's labels are found in
// the sibling labels/ folder.
//
// Raw scans may come as a .bin or .pcd, a sequence folder of either, or a bag; a frame of a run
// whose lasers its point order does not give (a partial scan) is projected by elevation with a
// warning, a lone scan refused. Output folder: velodyne/*.bin (the augmented static scans, or the SLAM input chosen),
// labels/*.label (the mask of every input point), augment.json (the input, relative to the folder, and what
// velodyne/ holds), and on request ply/, npy/ ([3, h, w] augmented images) and png/ (bird's-eye
// views: input, augmented, mask). Range-image input writes augmented.npy [N, 3, h, w] and mask.npy [N, h, w] (the
// .label encoding per pixel of the network's image, 0 where the input had no return).
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "augment/augmenter.hpp"
#include "augment/slam_points.hpp"
#include "mask/mask_quality.hpp"

namespace glidr::augment {

/// The topics of an augmented bag: the SLAM input, and the input points with a uint32 `label`
/// field (9 static, 251 dynamic, as labels/*.label).
inline const char* kStaticTopic = "/glidr/static";
inline const char* kMaskTopic = "/glidr/mask";

struct RunOptions {
  /// A .bin or .pcd scan, a .npy of [N,] 3, H, W xyz images, a sequence folder, or a .bag of
  /// sensor_msgs/PointCloud2
  std::filesystem::path in;
  /// A folder, made if missing and removed again if the run fails before writing; or a .bag
  /// (kStaticTopic and kMaskTopic, one message each per input scan, its stamp and frame), put in
  /// place only when the run succeeds
  std::filesystem::path out;
  std::string topic;  // a bag's PointCloud2 topic; empty: its only one
  bool png = false, ply = false, npy = false;
  std::size_t max_frames = 0;                   // 0: all
  SlamPoints slam_points = SlamPoints::Masked;  // what velodyne/ (and ply/) hold: the SLAM input
};

/// Everything the frames of one run add up to.
struct RunTotals {
  std::size_t frames_by_elevation = 0;  // frames whose lasers were not found (partial scans)
  std::size_t frames = 0, points_in = 0, points_out = 0, dynamic = 0, ground = 0, unlabelled = 0, labelled_frames = 0;
  double infer_ms = 0, frame_ms = 0;             // sums over the frames
  mask::MaskQuality quality;                     // of the labelled frames
  std::vector<mask::MaskQuality> frame_quality;  // each labelled frame's own, in order
};

/// Progress on stderr; fails with one line naming the file.
RunTotals run(Augmenter& augmenter, const RunOptions& options);

/// {frames, frames_by_elevation, points_in, points_out, dynamic_points, ground_points, unlabelled_points, tau_m,
/// infer_ms, frame_ms (means), out, mask: {frames, precision, recall, iou, per_frame: [[TP, FP,
/// FN] of each labelled frame, for paired comparisons]} or null}.
nlohmann::json to_json(const RunTotals& totals, const RunOptions& options, float tau);

}  // namespace glidr::augment
