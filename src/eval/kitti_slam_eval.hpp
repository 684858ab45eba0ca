#pragma once
// Does augmentation help navigation on real scans? On a real KITTI sequence
// (velodyne/, the official poses.txt and calib.txt; no labels, no static twin) KISS-ICP-class
// odometry (odometry/pipeline.hpp) on
//   dense        the raw scans as recorded (the reference);
//   raw          the raw scans sparsified to the network's input (the baseline to beat);
//   NAME/INPUT   each model's augmented frames as each SLAM input (augment/slam_points.hpp);
// each with deskewing off and on (METHOD+deskew: constant velocity, times from the azimuth).
// Every frame is registered, but the trajectories are scored from `judge_from` on: over KITTI
// 00's first ~15 frames the official poses disagree with the scans (several independent ICPs
// measure 0.68-0.80 m a frame against their 0.86; shared/data/kitti-00-frames-0-49/SOURCE.md).
// The ground stays in, as in `glidr odometry`: real roads are rough enough to register.
//
// Where there are no poses (a sequence without poses.txt, or a bag of PointCloud2), the reference
// is the dense scans' own odometry (`dense`, with the first deskew setting): every method is
// scored against it, its distance travelled and the RMS position gap beside ATE and RPE. A frame
// whose lasers its point order does not give (a partial scan) is projected by elevation with a
// warning naming it.
#include <filesystem>
#include <string>
#include <vector>

#include "eval/slam_eval.hpp"

namespace glidr::eval {

struct KittiSlamOptions {
  std::filesystem::path sequence;  // velodyne/ (poses.txt and calib.txt where there are poses), or a .bag
  std::string topic;               // a bag's PointCloud2 topic; empty: its only one
  std::vector<ModelSpec> models;
  std::vector<augment::SlamPoints> slam_points = {augment::SlamPoints::Output, augment::SlamPoints::Masked,
                                                  augment::SlamPoints::Hybrid};
  std::vector<bool> deskew = {false, true};  // the settings each method runs with
  /// The raw scans' profile (data/projection.hpp): by laser, as `glidr augment`'s default.
  std::string sensor = "hdl64-rings";
  std::size_t judge_from = 20;         // the first frame scored
  std::size_t max_frames = 0;          // 0: all
  odometry::OdometryOptions odometry;  // its deskew is set per method
  int threads = 0;
  std::filesystem::path png_dir;  // one trajectory picture when not empty
};

/// dense, raw, NAME/INPUT, each as METHOD and/or METHOD+deskew per `deskew`.
std::vector<std::string> kitti_slam_methods(const KittiSlamOptions& options);

/// {the sequence folder's name: {method: score}}; scores over frames judge_from.. (rigidity too).
/// Progress on stderr; one-line errors for a missing folder, bag or checkpoint, and for a
/// sequence too short to judge.
SlamResult kitti_slam_evaluate(const KittiSlamOptions& options);

}  // namespace glidr::eval
