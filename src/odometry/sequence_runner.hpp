#pragma once
// Odometry over a whole sequence folder or a bag of PointCloud2 (what `glidr odometry` and the Python module run): the
// scans read in order, optionally sparsified through the projection, registered one by one, and
// scored against the ground truth when there is one (KISS-ICP's pipeline.py over its KITTI
// loader). The ground truth loader owns KITTI's quirk: its poses are the left camera's.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>

#include "data/projection.hpp"
#include "data/sequence.hpp"
#include "odometry/pipeline.hpp"
#include "odometry/trajectory_metrics.hpp"

namespace glidr::odometry {

struct GroundTruth {
  std::filesystem::path path;  // empty: none
  Trajectory poses;            // T_world_lidar, one per scan
};

/// `gt`, or the sequence's poses.txt when `gt` is empty, as T_world_lidar: KITTI camera poses are
/// converted when the sequence's calib.txt has a non-identity Tr. No poses: an empty result.
/// Fails naming the file when its count differs from the scans'.
GroundTruth load_ground_truth(const data::SequenceFiles& sequence, const std::filesystem::path& gt = {});

struct SequenceRunOptions {
  std::filesystem::path sequence;            // the folder holding the scans' folder, or a .bag
  std::string topic;                         // a bag's PointCloud2 topic; empty: its only one
  std::filesystem::path scans = "velodyne";  // relative to it: velodyne, static/velodyne, ...
  std::filesystem::path ground_truth;        // empty: the sequence's poses.txt, if any
  data::ImageOptions image;                  // strides > 1: register the sparse scans
  std::size_t max_frames = 0;                // 0: all
  OdometryOptions odometry;
};

struct SequenceRun {
  std::filesystem::path source;          // the scans' folder, or the bag
  Trajectory poses;                      // T_world_lidar, one per registered frame
  double odometry_seconds = 0;           // registration only (reading and sparsifying not counted)
  GroundTruth truth;                     // cut to the registered frames
  std::optional<TrajectoryScore> score;  // with a ground truth
};

/// Progress on stderr. Fails with one line naming the folder or file.
SequenceRun run_sequence(const SequenceRunOptions& options);

/// {frames, hz, odometry_s, source[, gt, ate_m, rpe_trans_m, rpe_rot_deg, kitti_segments,
/// kitti_t_err_pct, kitti_r_err_deg_per_100m]}: null for a metric without data.
nlohmann::json to_json(const SequenceRun& run);

}  // namespace glidr::odometry
