#include "eval/slam_eval.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

#include "augment/augmenter.hpp"
#include "data/error.hpp"
#include "data/kitti.hpp"
#include "data/png.hpp"
#include "data/progress.hpp"
#include "data/semantic_kitti.hpp"
#include "data/sequence.hpp"
#include "mask/ground.hpp"
#include "odometry/trajectory_picture.hpp"

namespace glidr::eval {
namespace {

const data::Rgb kColours[] = {{30, 30, 30}, {220, 40, 40}, {240, 150, 20}, {20, 80, 230}, {30, 170, 60}, {160, 60, 200}};

SlamScore score(const odometry::Trajectory& estimate, const odometry::Trajectory& truth) {
  SlamScore s;
  s.frames = estimate.size();
  const auto ate = odometry::absolute_trajectory_error(estimate, truth);
  const auto rpe = odometry::relative_pose_error(estimate, truth);
  const auto kitti = odometry::kitti_segment_errors(estimate, truth);
  s.ate_m = ate.rmse_m;
  s.rpe_trans_m = rpe.trans_rmse_m;
  s.rpe_rot_deg = rpe.rot_rmse_deg;
  s.kitti_t_err_pct = kitti.segments > 0 ? kitti.t_err_pct : std::nan("");
  for (const auto& T : estimate) s.poses.push_back(ate.T_gt_estimate * T);
  return s;
}

/// A scan without its ground (mask/ground.hpp), for every method alike. On the simulator's flat
/// roads the ground rings lie at ranges fixed by the beam elevations wherever the sensor is, so
/// they pull point-to-point ICP towards zero motion (on 16 x 128 scans they pin it there: 8.5 m
/// ATE over 40 frames of sequence 10 with them, 0.12 m without); the walls, poles and trees carry
/// the motion.
data::Scan without_ground(const data::Scan& scan) {
  const auto ground = mask::ground_points(scan);
  data::Scan kept;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (!ground[i]) kept.push_back(scan[i]);
  return kept;
}

std::string format(double v) {
  if (!std::isfinite(v)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", v);
  return text;
}

}  // namespace

std::vector<std::string> slam_methods(const SlamEvalOptions& options) {
  std::vector<std::string> names = {"dense-static", "dynamic", "segmented-out"};
  for (const auto& m : options.models) names.push_back(m.name);
  return names;
}

SlamResult slam_evaluate(const SlamEvalOptions& options) {
  std::vector<std::unique_ptr<augment::Augmenter>> models;
  for (const auto& spec : options.models) {
    augment::AugmentOptions a;
    a.threads = options.threads;
    a.image.sensor = data::sensor_profile("sim-hdl64");
    models.push_back(std::make_unique<augment::Augmenter>(spec.checkpoint, a));
  }
  // Every method sees the sparsification of the first model's input (16 x 128 without models),
  // through the simulator's sensor profile.
  data::ImageOptions sparse;
  if (!models.empty()) {
    sparse = models[0]->image_options();
  } else {
    sparse.sensor = data::sensor_profile("sim-hdl64");
    sparse.col_stride = 8;
    sparse.beam_stride = 4;
  }
  const auto names = slam_methods(options);
  SlamResult result;
  for (const auto& id : options.sequences) {
    const auto dir = options.root / "sequences" / id;
    auto dynamic = data::open_sequence(dir);
    auto statics = data::open_sequence(dir, std::filesystem::path("static") / "velodyne");
    if (!dynamic.has_labels()) fail(dir / "labels", "the segmented-out method needs labels");
    if (dynamic.poses.empty()) fail(dir / "poses.txt", "no such file (ground truth needed)");
    if (statics.frames() != dynamic.frames()) {
      fail(statics.dir / "static", std::to_string(statics.frames()) + " static scans for " + std::to_string(dynamic.frames()) + " dynamic ones");
    }
    auto truth = data::read_poses(dynamic.poses);
    if (truth.size() != dynamic.frames()) {
      fail(dynamic.poses, std::to_string(truth.size()) + " poses for " + std::to_string(dynamic.frames()) + " scans");
    }
    std::size_t frames = dynamic.frames();
    if (options.max_frames > 0) frames = std::min(frames, options.max_frames);
    truth.resize(frames);
    std::vector<odometry::OdometryPipeline> pipelines(names.size(), odometry::OdometryPipeline(options.odometry));
    Progress progress("slam-eval " + id, frames);
    for (std::size_t i = 0; i < frames; ++i) {
      const auto scan = data::read_bin(dynamic.scans[i]);
      const auto labels = data::read_labels(dynamic.labels[i], (long long)scan.size());
      pipelines[0].register_frame(without_ground(data::read_bin(statics.scans[i])));
      std::vector<std::uint32_t> sparse_labels;
      const auto sparse_scan = data::back_project(data::project_image(scan, &labels, sparse).image, &sparse_labels);
      pipelines[1].register_frame(without_ground(sparse_scan));
      data::Scan segmented;
      for (std::size_t p = 0; p < sparse_scan.size(); ++p) {
        if (!data::is_movable(data::semantic_id(sparse_labels[p]))) segmented.push_back(sparse_scan[p]);
      }
      pipelines[2].register_frame(without_ground(segmented));
      for (std::size_t m = 0; m < models.size(); ++m) pipelines[3 + m].register_frame(without_ground(models[m]->raw_scan(scan).points));
      progress.update(i + 1);
    }
    progress.finish();
    std::vector<odometry::NamedTrajectory> pictures;
    for (std::size_t m = 0; m < names.size(); ++m) {
      result[id][names[m]] = score(pipelines[m].poses(), truth);
      pictures.push_back({names[m], result[id][names[m]].poses, kColours[m % std::size(kColours)]});
    }
    if (!options.png_dir.empty()) {
      std::filesystem::create_directories(options.png_dir);
      data::write_png(options.png_dir / ("slam-" + id + ".png"), odometry::trajectories_picture(pictures, &truth));
    }
  }
  return result;
}

nlohmann::json to_json(const SlamResult& result) {
  nlohmann::json j;
  for (const auto& [id, methods] : result) {
    for (const auto& [name, s] : methods) {
      j[id][name] = {{"frames", s.frames},
                     {"ate_m", s.ate_m},
                     {"rpe_trans_m", s.rpe_trans_m},
                     {"rpe_rot_deg", s.rpe_rot_deg},
                     {"kitti_t_err_pct", std::isfinite(s.kitti_t_err_pct) ? nlohmann::json(s.kitti_t_err_pct) : nlohmann::json(nullptr)}};
    }
  }
  return j;
}

std::string to_markdown(const SlamResult& result, const SlamEvalOptions& options) {
  const auto names = slam_methods(options);
  std::string header = "| Method |", rule = "|---|";
  for (const auto& [id, methods] : result) {
    header += " " + id + " |";
    rule += "---|";
  }
  std::string ate = "ATE (m)\n\n" + header + "\n" + rule + "\n";
  std::string rpe = "RPE translation (m) / rotation (deg), delta 1 frame\n\n" + header + "\n" + rule + "\n";
  for (const auto& name : names) {
    ate += "| " + name + " |";
    rpe += "| " + name + " |";
    for (const auto& [id, methods] : result) {
      const auto& s = methods.at(name);
      ate += " " + format(s.ate_m) + " |";
      rpe += " " + format(s.rpe_trans_m) + " / " + format(s.rpe_rot_deg) + " |";
    }
    ate += "\n";
    rpe += "\n";
  }
  return ate + "\n" + rpe;
}

}  // namespace glidr::eval
