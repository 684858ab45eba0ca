// glidr odometry: KISS-ICP-class LiDAR odometry over a sequence, with trajectory errors against
// ground truth when there is one.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "data/atomic_file.hpp"
#include "data/error.hpp"
#include "data/kitti.hpp"
#include "data/png.hpp"
#include "data/progress.hpp"
#include "data/projection.hpp"
#include "data/sequence.hpp"
#include "image_options.hpp"
#include "odometry/pipeline.hpp"
#include "odometry/trajectory_metrics.hpp"
#include "odometry/trajectory_picture.hpp"

namespace glidr::cli {
namespace {

/// "velodyne", "static" (our simulator's static twin) or a folder (relative to the sequence).
std::filesystem::path scan_subdir(const std::string& source) {
  if (source == "velodyne") return "velodyne";
  if (source == "static") return std::filesystem::path("static") / "velodyne";
  return source;
}

/// The ground truth as T_world_lidar: `gt` or the sequence's poses.txt; KITTI camera poses are
/// converted when the sequence's calib.txt has a non-identity Tr. Empty when there is none.
odometry::Trajectory ground_truth(const data::SequenceFiles& seq, const std::string& gt, std::filesystem::path& used) {
  used = gt.empty() ? seq.poses : std::filesystem::path(gt);
  if (used.empty()) return {};
  odometry::Trajectory poses = data::read_poses(used);
  if (poses.size() != seq.frames()) {
    fail(used, std::to_string(poses.size()) + " poses for " + std::to_string(seq.frames()) + " scans");
  }
  if (!seq.calib.empty()) {
    const data::Calibration calib = data::read_calib(seq.calib);
    if (!calib.T_cam0_velo.isIdentity(1e-12)) poses = odometry::camera_to_lidar_poses(poses, calib.T_cam0_velo);
  }
  return poses;
}

/// A JSON number, or null for a metric without data.
nlohmann::json number_or_null(double v, bool valid) { return valid ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

void register_odometry(CLI::App& app) {
  auto* cmd = app.add_subcommand("odometry", "LiDAR odometry (KISS-ICP-class) over a sequence, with ATE/RPE/KITTI errors");
  struct Flags {
    std::string in, source = "velodyne", out, gt, png;
    bool json = false, deskew = false;
    std::size_t max_frames = 0;
    double max_range = odometry::OdometryConfig{}.max_range, min_range = odometry::OdometryConfig{}.min_range;
    double voxel_size = 0.0;
  };
  auto flags = std::make_shared<Flags>();
  auto image = std::make_shared<ImageFlags>();
  cmd->add_option("--in", flags->in, "Sequence folder (holding velodyne/)")->required();
  cmd->add_option("--source", flags->source,
                  "Scans: velodyne, static (the simulator's static twin) or a folder relative to --in")
      ->capture_default_str();
  cmd->add_option("--out", flags->out, "Write the estimated poses (KITTI poses.txt, T_world_lidar)");
  cmd->add_option("--gt", flags->gt,
                  "Ground-truth poses (default: the sequence's poses.txt; KITTI camera poses are converted "
                  "with calib.txt's Tr)");
  cmd->add_option("--png", flags->png, "Draw the bird's-eye trajectory, estimate (aligned) over ground truth");
  cmd->add_flag("--json", flags->json, "Print the figures as one JSON object");
  cmd->add_flag("--deskew", flags->deskew, "Constant-velocity motion compensation (times from the azimuth)");
  cmd->add_option("--max-frames", flags->max_frames, "Register only the first N frames (0: all)")->capture_default_str();
  cmd->add_option("--max-range", flags->max_range, "Maximum range, metres")->capture_default_str();
  cmd->add_option("--min-range", flags->min_range, "Minimum range, metres")->capture_default_str();
  cmd->add_option("--voxel-size", flags->voxel_size, "Map voxel size, metres (0: max range / 100)")->capture_default_str();
  add_image_flags(cmd, image);  // --beam-stride / --col-stride sparsify through the projection
  cmd->callback([=] {
    for (const auto& target : {flags->out, flags->png})
      if (!target.empty()) check_output_target(target);
    const data::ImageOptions options = image->resolve();
    const bool sparsify = options.col_stride > 1 || options.beam_stride > 1;
    odometry::OdometryConfig config;
    config.max_range = flags->max_range;
    config.min_range = flags->min_range;
    config.voxel_size = flags->voxel_size > 0.0 ? flags->voxel_size : flags->max_range / 100.0;
    config.deskew = flags->deskew;
    try {
      config.validate();
    } catch (const std::invalid_argument& e) {
      throw CLI::ValidationError("--max-range/--min-range/--voxel-size", e.what());
    }

    const auto wall_start = std::chrono::steady_clock::now();
    data::SequenceFiles seq = data::open_sequence(flags->in, scan_subdir(flags->source));
    std::filesystem::path gt_path;
    odometry::Trajectory truth = ground_truth(seq, flags->gt, gt_path);
    if (flags->max_frames > 0 && flags->max_frames < seq.frames()) {
      seq.scans.resize(flags->max_frames);
      if (!truth.empty()) truth.resize(flags->max_frames);
    }

    odometry::OdometryPipeline pipeline(config);
    Progress progress("odometry", seq.frames());
    double odometry_seconds = 0.0;
    for (std::size_t i = 0; i < seq.frames(); ++i) {
      data::Scan scan = data::read_bin(seq.scans[i]);
      if (sparsify) scan = data::back_project(data::project_image(scan, nullptr, options).image);
      const auto start = std::chrono::steady_clock::now();
      pipeline.register_frame(scan);
      odometry_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      progress.update(i + 1);
    }
    progress.finish();
    const odometry::Trajectory& estimate = pipeline.poses();
    if (!flags->out.empty()) data::write_poses(flags->out, estimate);

    // hz: frames per second of the odometry itself (scan reading and sparsification not counted).
    nlohmann::json report = {{"frames", seq.frames()},
                             {"hz", double(seq.frames()) / std::max(odometry_seconds, 1e-9)},
                             {"odometry_s", odometry_seconds},
                             {"source", seq.scans.front().parent_path().string()}};
    odometry::Trajectory aligned = estimate;
    if (!truth.empty()) {
      const auto ate = odometry::absolute_trajectory_error(estimate, truth);
      const auto rpe = odometry::relative_pose_error(estimate, truth);
      const auto kitti = odometry::kitti_segment_errors(estimate, truth);
      for (auto& T : aligned) T = ate.T_gt_estimate * T;
      report["gt"] = gt_path.string();
      report["ate_m"] = ate.rmse_m;
      report["rpe_trans_m"] = number_or_null(rpe.trans_rmse_m, rpe.pairs > 0);
      report["rpe_rot_deg"] = number_or_null(rpe.rot_rmse_deg, rpe.pairs > 0);
      report["kitti_segments"] = kitti.segments;
      report["kitti_t_err_pct"] = number_or_null(kitti.t_err_pct, kitti.segments > 0);
      report["kitti_r_err_deg_per_100m"] = number_or_null(kitti.r_err_deg_per_100m, kitti.segments > 0);
    }
    if (!flags->png.empty()) {
      data::write_png(flags->png, odometry::trajectory_picture(aligned, truth.empty() ? nullptr : &truth));
    }
    report["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

    if (flags->json) {
      std::cout << report.dump() << "\n";
      return;
    }
    std::printf("%zu frames at %.1f Hz (odometry only)\n", seq.frames(), report["hz"].get<double>());
    if (!flags->out.empty()) std::printf("wrote %s\n", flags->out.c_str());
    if (!truth.empty()) {
      std::printf("against %s: ATE %.3f m", gt_path.c_str(), report["ate_m"].get<double>());
      if (report["rpe_trans_m"].is_number())
        std::printf(", RPE %.3f m / %.3f deg", report["rpe_trans_m"].get<double>(), report["rpe_rot_deg"].get<double>());
      if (report["kitti_t_err_pct"].is_number())
        std::printf(", KITTI %.2f %% / %.3f deg/100 m over %zu segments", report["kitti_t_err_pct"].get<double>(),
                    report["kitti_r_err_deg_per_100m"].get<double>(), report["kitti_segments"].get<std::size_t>());
      std::printf("\n");
    }
  });
}

}  // namespace glidr::cli
