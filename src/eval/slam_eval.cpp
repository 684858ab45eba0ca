#include "eval/slam_eval.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <utility>

#include "augment/augmenter.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "data/kitti.hpp"
#include "data/png.hpp"
#include "data/semantic_kitti.hpp"
#include "data/sequence.hpp"
#include "mask/ground.hpp"
#include "odometry/preprocessing.hpp"
#include "odometry/rigidity.hpp"
#include "odometry/sequence_runner.hpp"
#include "odometry/trajectory_picture.hpp"

namespace glidr::eval {
namespace {

const data::Rgb kColours[] = {{30, 30, 30},  {220, 40, 40}, {240, 150, 20},
                              {20, 80, 230}, {30, 170, 60}, {160, 60, 200}};

/// A scan without its ground (mask/ground.hpp), for every method alike. On the simulator's roads
/// the ground rings lie at nearly the same ranges wherever the sensor is, so they pull
/// point-to-point ICP towards zero motion. On the flat roads of the first simulator they pinned 16 x 128
/// odometry (8.5 m ATE over 40 frames of sequence 10 with them, 0.12 m without); on the
/// undulating ones the dense scans register with them (town-tiny 00, 100 frames: ATE 0.034 m with,
/// 0.044 without) but the sparse ones still drift (dynamic scans 24.7 m with, 0.24 without).
Scan without_ground(const Scan& scan) {
  const auto ground = mask::ground_points(scan);
  Scan kept;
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
  std::vector<std::string> names = {"dense-static", "dynamic", "segmented-out", "moving-out"};
  for (auto& name : model_input_names(options.models, options.slam_points)) names.push_back(std::move(name));
  return names;
}

std::vector<std::string> model_input_names(const std::vector<ModelSpec>& models,
                                           const std::vector<augment::SlamPoints>& inputs) {
  std::vector<std::string> names;
  for (const auto& m : models)
    for (auto input : inputs) names.push_back(m.name + "/" + augment::slam_points_name(input));
  return names;
}

SlamModels::SlamModels(const std::vector<ModelSpec>& specs, int threads, const std::string& sensor) {
  for (const auto& spec : specs) {
    augment::AugmentOptions a;
    a.threads = threads;
    a.image.sensor = data::sensor_profile(sensor);
    models_.push_back(std::make_unique<augment::Augmenter>(spec.checkpoint, a));
  }
  sparse_ = models_.empty() ? data::ImageOptions::sparse(sensor) : models_[0]->image_options();
}

std::vector<SlamModels::Frame> SlamModels::slam_inputs(const Scan& scan,
                                                       const std::vector<augment::SlamPoints>& inputs) {
  std::vector<Frame> out;
  for (const auto& model : models_) {
    const auto augmented = model->raw_scan(scan, augment::RowFallback::ByElevation);  // a partial scan by elevation
    for (auto input : inputs) {
      if (augment::is_registration(input))
        out.push_back({augment::input_points(augmented, input == augment::SlamPoints::Confirmed),
                       augment::slam_points(augmented, augment::SlamPoints::Masked), input});
      else
        out.push_back({augment::slam_points(augmented, input), {}, input});
    }
  }
  return out;
}

void SlamModels::Frame::register_with(odometry::OdometryPipeline& odometry, const Points3d& points,
                                      const Points3d& static_points) const {
  if (input == augment::SlamPoints::Guarded)
    odometry.register_frame(points, static_points);
  else if (input == augment::SlamPoints::Confirmed)
    odometry.register_confirmed(static_points, points);
  else
    odometry.register_frame(points);
}

Scan SlamModels::Frame::all_points() const {
  if (input != augment::SlamPoints::Confirmed) return points;
  Scan all = static_points;
  all.insert(all.end(), points.begin(), points.end());
  return all;
}

SlamResult slam_evaluate(const SlamEvalOptions& options) {
  // Made now, so that a picture folder that cannot be made fails before the run, not after it.
  std::optional<OutputFolder> png_folder;
  if (!options.png_dir.empty()) png_folder.emplace(options.png_dir);
  SlamModels models(options.models, options.threads, "sim-hdl64");  // the simulator's sensor profile
  const auto& sparse = models.sparse();
  const auto names = slam_methods(options);
  SlamResult result;
  for (const auto& id : options.sequences) {
    const auto dir = options.root / "sequences" / id;
    auto dynamic = data::open_sequence(dir);
    auto statics = data::open_sequence(dir, std::filesystem::path("static") / "velodyne");
    if (!dynamic.has_labels()) fail(dir / "labels", "the segmented-out and moving-out methods need labels");
    if (dynamic.poses.empty()) fail_io(dir / "poses.txt", "no such file (ground truth needed)");
    if (statics.frames() != dynamic.frames()) {
      fail(statics.dir / "static", std::to_string(statics.frames()) + " static scans for " +
                                       std::to_string(dynamic.frames()) + " dynamic ones");
    }
    auto truth = odometry::load_ground_truth(dynamic).poses;
    std::size_t frames = dynamic.frames();
    if (options.max_frames > 0) frames = std::min(frames, options.max_frames);
    truth.resize(frames);
    std::vector<odometry::OdometryPipeline> pipelines(names.size(), odometry::OdometryPipeline(options.odometry));
    std::vector<odometry::RigidityMeter> rigidity(names.size());
    const auto cut = [&](const Scan& points) {
      return odometry::to_points(options.remove_ground ? without_ground(points) : points);
    };
    auto run = [&](std::size_t method, const Scan& points, std::size_t frame) {
      const auto kept = cut(points);
      pipelines[method].register_frame(kept);
      rigidity[method].add(kept, truth[frame]);
    };
    Progress progress("slam-eval " + id, frames);
    for (std::size_t i = 0; i < frames; ++i) {
      const auto scan = data::read_bin(dynamic.scans[i]);
      const auto labels = data::read_labels(dynamic.labels[i], (long long)scan.size());
      run(0, data::read_bin(statics.scans[i]), i);
      std::vector<std::uint32_t> sparse_labels;
      const auto sparse_scan = data::sparse_scan(scan, sparse, &labels, &sparse_labels);
      run(1, sparse_scan, i);
      Scan segmented, moving_out;
      for (std::size_t p = 0; p < sparse_scan.size(); ++p) {
        const auto semantic = data::semantic_id(sparse_labels[p]);
        if (!data::is_movable(semantic)) segmented.push_back(sparse_scan[p]);
        if (!data::is_moving(semantic)) moving_out.push_back(sparse_scan[p]);
      }
      run(2, segmented, i);
      run(3, moving_out, i);
      std::size_t method = 4;
      for (const auto& input : models.slam_inputs(scan, options.slam_points)) {
        const auto kept = cut(input.points);
        input.register_with(pipelines[method], kept, cut(input.static_points));
        rigidity[method++].add(input.input == augment::SlamPoints::Confirmed ? cut(input.all_points()) : kept,
                               truth[i]);
      }
      progress.update(i + 1);
    }
    progress.finish();
    for (std::size_t m = 0; m < names.size(); ++m)
      result[id][names[m]] = {odometry::score_trajectory(pipelines[m].poses(), truth), rigidity[m].rigidity_m(),
                              pipelines[m].empty_frames(), pipelines[m].overruled_frames()};
    if (!options.png_dir.empty()) {
      write_trajectories_png(options.png_dir / ("slam-" + id + ".png"),
                             "Simulated sequence " + id + ", aligned to the ground truth", result[id], names, truth);
    }
  }
  if (png_folder) png_folder->keep();
  return result;
}

void write_trajectories_png(const std::filesystem::path& png, const std::string& title,
                            const std::map<std::string, SlamScore>& scores, const std::vector<std::string>& methods,
                            const odometry::Trajectory& truth, const std::string& reference) {
  std::vector<odometry::NamedTrajectory> pictures;
  for (std::size_t m = 0; m < methods.size(); ++m) {
    // More methods than colours: spread them over the colour map instead (no two alike).
    const auto colour = methods.size() <= std::size(kColours)
                            ? kColours[m]
                            : data::colour_map(0.9f * float(m) / float(methods.size() - 1));
    pictures.push_back({methods[m], scores.at(methods[m]).trajectory.aligned, colour});
  }
  if (png.has_parent_path()) std::filesystem::create_directories(png.parent_path());
  data::write_png(png, odometry::trajectories_picture(pictures, &truth, title, 800, reference));
}

nlohmann::json to_json(const SlamResult& result) {
  nlohmann::json j;
  for (const auto& [id, methods] : result) {
    for (const auto& [name, score] : methods) {
      const auto& s = score.trajectory;
      const bool segments = s.kitti.segments > 0;
      j[id][name] = {
          {"frames", s.frames},
          {"distance_m", s.distance_m},
          {"reference_distance_m", s.reference_distance_m},
          {"gap_rms_m", s.gap_rms_m},
          {"ate_m", s.ate.rmse_m},
          {"rpe_trans_m", s.rpe.trans_rmse_m},
          {"rpe_rot_deg", s.rpe.rot_rmse_deg},
          {"kitti_t_err_pct", segments ? nlohmann::json(s.kitti.t_err_pct) : nlohmann::json(nullptr)},
          {"kitti_r_err_deg_per_100m", segments ? nlohmann::json(s.kitti.r_err_deg_per_100m) : nlohmann::json(nullptr)},
          {"rigidity", score.rigidity_m},
          {"empty_frames", score.empty_frames},
          {"overruled_frames", score.overruled_frames}};
    }
  }
  return j;
}

std::string to_markdown(const SlamResult& result, const std::vector<std::string>& methods) {
  std::string header = "| Method |", rule = "|---|";
  for (const auto& [id, methods] : result) {
    header += " " + id + " |";
    rule += "---|";
  }
  // One table a figure: its title and each method's cell per sequence.
  auto table = [&](const std::string& title, const std::function<std::string(const SlamScore&)>& cell) {
    std::string text = title + "\n\n" + header + "\n" + rule + "\n";
    for (const auto& name : methods) {
      text += "| " + name + " |";
      for (const auto& [id, methods] : result) text += " " + cell(methods.at(name)) + " |";
      text += "\n";
    }
    return text;
  };
  const auto kitti = [](const SlamScore& s) {
    const auto& k = s.trajectory.kitti;
    return k.segments > 0 ? format(k.t_err_pct) + " / " + format(k.r_err_deg_per_100m) : std::string("-");
  };
  // An input that left frames empty drifts at its guesses: say so beside its score.
  std::string empty;
  for (const auto& name : methods) {
    for (const auto& [id, scores] : result) {
      if (const auto n = scores.at(name).empty_frames)
        empty += (empty.empty() ? "" : ", ") + name + " " + id + ": " + std::to_string(n);
    }
  }
  if (!empty.empty())
    empty = "\nFrames with no point to register, each placed at its constant-velocity guess: " + empty + ".\n";
  // The guarded inputs: how often the masked points' registration was taken.
  std::string overruled;
  for (const auto& name : methods) {
    if (name.find("/guarded") == std::string::npos) continue;
    for (const auto& [id, scores] : result) {
      const SlamScore& s = scores.at(name);
      overruled += (overruled.empty() ? "" : ", ") + name + " " + id + ": " + std::to_string(s.overruled_frames);
    }
  }
  if (!overruled.empty()) empty += "\nGuarded frames registered by their masked points: " + overruled + ".\n";
  return table("ATE (m)", [](const SlamScore& s) { return format(s.trajectory.ate.rmse_m); }) + "\n" +
         table("Distance travelled (m) against the reference's, and the RMS position gap to it (m), unaligned",
               [](const SlamScore& s) {
                 const auto& t = s.trajectory;
                 return format(t.distance_m) + " of " + format(t.reference_distance_m) + ", gap " + format(t.gap_rms_m);
               }) +
         "\n" +
         table("RPE translation (m) / rotation (deg), delta 1 frame",
               [](const SlamScore& s) {
                 return format(s.trajectory.rpe.trans_rmse_m) + " / " + format(s.trajectory.rpe.rot_rmse_deg);
               }) +
         "\n" + table("KITTI drift, translation (%) / rotation (deg / 100 m)", kitti) + "\n" +
         table(
             "Rigidity (m): RMS distance of a frame's points to the previous frame's under the true motion, capped at "
             "1 m",
             [](const SlamScore& s) { return format(s.rigidity_m); }) +
         empty;
}

}  // namespace glidr::eval
