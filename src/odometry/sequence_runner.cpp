#include "odometry/sequence_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "data/kitti.hpp"
#include "data/pcd.hpp"
#include "ros_io/bag.hpp"

namespace glidr::odometry {
namespace {

/// A JSON number, or null for a metric without data.
nlohmann::json number_or_null(double v, bool valid) { return valid ? nlohmann::json(v) : nlohmann::json(nullptr); }

/// A scan as options' image sees it; a frame whose lasers its point order does not give (a
/// partial scan) is projected by elevation, with a warning naming it, so that the run goes on.
Scan sparse_frame(const Scan& scan, const data::ImageOptions& image, const std::string& name) {
  std::string why;
  Scan sparse = data::sparse_scan_or_by_elevation(scan, image, why);
  if (!why.empty())
    std::fprintf(stderr, "odometry: warning: %s: projected by elevation (%s)\n", name.c_str(), why.c_str());
  return sparse;
}

}  // namespace

GroundTruth load_ground_truth(const data::SequenceFiles& sequence, const std::filesystem::path& gt) {
  GroundTruth truth;
  truth.path = gt.empty() ? sequence.poses : gt;
  if (truth.path.empty()) return truth;
  truth.poses = data::read_poses(truth.path);
  if (truth.poses.size() != sequence.frames()) {
    fail(truth.path, std::to_string(truth.poses.size()) + " poses for " + std::to_string(sequence.frames()) + " scans");
  }
  if (!sequence.calib.empty()) {
    const data::Calibration calib = data::read_calib(sequence.calib);
    if (!calib.T_cam0_velo.isIdentity(1e-12)) truth.poses = camera_to_lidar_poses(truth.poses, calib.T_cam0_velo);
  }
  return truth;
}

SequenceRun run_sequence(const SequenceRunOptions& options) {
  SequenceRun run;
  OdometryPipeline pipeline(options.odometry);
  auto register_frame = [&](const Scan& raw, const std::string& name) {
    const Scan scan = naming(name, [&] { return sparse_frame(raw, options.image, name); });
    if (scan.empty()) fail(name, "no finite point falls in the image: a frame odometry cannot register");
    const auto start = std::chrono::steady_clock::now();
    pipeline.register_frame(scan);
    run.odometry_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  if (ros_io::is_bag(options.sequence)) {  // a bag has no ground truth
    if (!options.ground_truth.empty())
      fail(options.sequence, "a bag has no scan count to check --gt against: run odometry on its sequence folder");
    ros_io::BagReader bag(options.sequence, options.topic);
    run.source = options.sequence;
    const std::size_t frames = options.max_frames > 0 ? std::min(options.max_frames, bag.size()) : bag.size();
    Progress progress("odometry", frames);
    ros_io::StampedScan scan;
    for (std::size_t i = 0; i < frames && bag.next(scan); ++i) {
      register_frame(scan.points, options.sequence.string() + " message " + std::to_string(i));
      progress.update(i + 1);
    }
    progress.finish();
  } else {
    data::SequenceFiles sequence = data::open_sequence(options.sequence, options.scans);
    run.truth = load_ground_truth(sequence, options.ground_truth);
    if (options.max_frames > 0 && options.max_frames < sequence.frames()) {
      sequence.scans.resize(options.max_frames);
      if (!run.truth.poses.empty()) run.truth.poses.resize(options.max_frames);
    }
    run.source = sequence.scans.front().parent_path();
    Progress progress("odometry", sequence.frames());
    for (std::size_t i = 0; i < sequence.frames(); ++i) {
      register_frame(naming(sequence.scans[i], [&] { return data::read_scan(sequence.scans[i]); }),
                     sequence.scans[i].string());
      progress.update(i + 1);
    }
    progress.finish();
  }
  run.poses = pipeline.poses();
  if (!run.truth.poses.empty()) run.score = score_trajectory(run.poses, run.truth.poses);
  return run;
}

nlohmann::json to_json(const SequenceRun& run) {
  // hz: frames per second of the odometry itself.
  nlohmann::json j = {{"frames", run.poses.size()},
                      {"hz", double(run.poses.size()) / std::max(run.odometry_seconds, 1e-9)},
                      {"odometry_s", run.odometry_seconds},
                      {"source", run.source.string()}};
  if (run.score) {
    const auto& s = *run.score;
    j["gt"] = run.truth.path.string();
    j["ate_m"] = s.ate.rmse_m;
    j["rpe_trans_m"] = number_or_null(s.rpe.trans_rmse_m, s.rpe.pairs > 0);
    j["rpe_rot_deg"] = number_or_null(s.rpe.rot_rmse_deg, s.rpe.pairs > 0);
    j["kitti_segments"] = s.kitti.segments;
    j["kitti_t_err_pct"] = number_or_null(s.kitti.t_err_pct, s.kitti.segments > 0);
    j["kitti_r_err_deg_per_100m"] = number_or_null(s.kitti.r_err_deg_per_100m, s.kitti.segments > 0);
  }
  return j;
}

}  // namespace glidr::odometry
