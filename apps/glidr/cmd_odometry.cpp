// glidr odometry: KISS-ICP-class LiDAR odometry over a sequence, with trajectory errors against
// ground truth when there is one.
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "data/kitti.hpp"
#include "data/png.hpp"
#include "image_options.hpp"
#include "odometry/sequence_runner.hpp"
#include "odometry/trajectory_picture.hpp"

namespace glidr::cli {
namespace {

/// "velodyne", "static" (our simulator's static twin) or a folder (relative to the sequence).
std::filesystem::path scan_subdir(const std::string& source) {
  if (source == "velodyne") return "velodyne";
  if (source == "static") return std::filesystem::path("static") / "velodyne";
  return source;
}

void print(const nlohmann::json& report, const odometry::SequenceRun& run, const std::string& out) {
  std::printf("%zu frames at %.1f Hz (odometry only)\n", run.poses.size(), report["hz"].get<double>());
  if (!out.empty()) std::printf("wrote %s\n", out.c_str());
  if (!run.score) return;
  std::printf("against %s: ATE %.3f m", run.truth.path.c_str(), report["ate_m"].get<double>());
  if (report["rpe_trans_m"].is_number())
    std::printf(", RPE %.3f m / %.3f deg", report["rpe_trans_m"].get<double>(), report["rpe_rot_deg"].get<double>());
  if (report["kitti_t_err_pct"].is_number())
    std::printf(", KITTI %.2f %% / %.3f deg/100 m over %zu segments", report["kitti_t_err_pct"].get<double>(),
                report["kitti_r_err_deg_per_100m"].get<double>(), report["kitti_segments"].get<std::size_t>());
  std::printf("\n");
}

}  // namespace

void register_odometry(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("odometry", "LiDAR odometry (KISS-ICP-class) over a sequence, with ATE/RPE/KITTI errors");
  struct Flags {
    std::string in, source = "velodyne", out, gt, png, topic;
    bool json = false;
    double voxel_size = 0.0;
  };
  auto flags = std::make_shared<Flags>();
  auto options = std::make_shared<odometry::SequenceRunOptions>();
  auto image = std::make_shared<ImageFlags>();
  auto& o = options->odometry;
  cmd->add_option("--in", flags->in, "Sequence folder (holding velodyne/ of .bin or .pcd), or a ROS bag of PointCloud2")
      ->required();
  cmd->add_option("--topic", flags->topic, "A bag's PointCloud2 topic (default: its only one)");
  cmd->add_option("--source", flags->source,
                  "Scans: velodyne, static (the simulator's static twin) or a folder relative to --in")
      ->capture_default_str();
  cmd->add_option("--out", flags->out, "Write the estimated poses (KITTI poses.txt, T_world_lidar)");
  cmd->add_option(
      "--gt", flags->gt,
      "Ground-truth poses (default: the sequence's poses.txt; KITTI camera poses are converted with calib.txt's Tr)");
  cmd->add_option("--png", flags->png, "Draw the bird's-eye trajectory, estimate (aligned) over ground truth");
  cmd->add_flag("--json", flags->json, "Print the figures as one JSON object");
  cmd->add_flag("--deskew", o.deskew, "Constant-velocity motion compensation (times from the azimuth)");
  cmd->add_option("--max-frames", options->max_frames, "Register only the first N frames (0: all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-range", o.max_range, "Maximum range, metres")->capture_default_str();
  cmd->add_option("--min-range", o.min_range, "Minimum range, metres")->capture_default_str();
  cmd->add_option("--voxel-size", flags->voxel_size, "Map voxel size, metres (0: max range / 100)")
      ->capture_default_str();
  cmd->add_option("--kernel-scale-factor", o.kernel_scale_factor,
                  "Geman-McClure kernel scale, times sigma (large: plain least squares within the 3 sigma gate)")
      ->capture_default_str();
  add_image_flags(cmd, image);  // --beam-stride / --col-stride sparsify through the projection
  cmd->callback([=] {
    for (const auto& target : {flags->out, flags->png})
      if (!target.empty()) check_output_target(target);
    odometry::SequenceRunOptions run_options = *options;
    run_options.sequence = flags->in;
    run_options.scans = scan_subdir(flags->source);
    run_options.ground_truth = flags->gt;
    run_options.topic = flags->topic;
    const bool bag = run_options.sequence.extension() == ".bag";
    if (!flags->topic.empty() && !bag) throw CLI::ValidationError("--topic", "is for a bag input");
    if (bag && flags->source != "velodyne")
      throw CLI::ValidationError("--source", "is for a sequence folder, not a bag");
    run_options.image = image->resolve();
    auto& odometry = run_options.odometry;
    odometry.voxel_size =
        flags->voxel_size == 0.0 ? odometry.max_range / 100.0 : flags->voxel_size;  // a bad one fails validate()
    try {
      odometry.validate();
    } catch (const Error& e) {
      throw CLI::ValidationError("--max-range/--min-range/--voxel-size/--kernel-scale-factor", e.what());
    }
    const auto wall_start = std::chrono::steady_clock::now();
    const auto run = odometry::run_sequence(run_options);
    if (!flags->out.empty()) data::write_poses(flags->out, run.poses);
    if (!flags->png.empty()) {
      const auto& truth = run.truth.poses;
      const std::string name = run.source.extension() == ".bag" ? run.source.filename().string()
                                                                : run.source.parent_path().filename().string();
      const std::string title = "Odometry, sequence " + name + (truth.empty() ? "" : " (aligned to the ground truth)");
      data::write_png(flags->png, odometry::trajectory_picture(run.score ? run.score->aligned : run.poses,
                                                               truth.empty() ? nullptr : &truth, title));
    }
    auto report = odometry::to_json(run);
    report["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    if (flags->json)
      std::cout << report.dump() << "\n";
    else
      print(report, run, flags->out);
  });
}

}  // namespace glidr::cli
