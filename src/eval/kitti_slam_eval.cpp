#include "eval/kitti_slam_eval.hpp"

#include <cstdio>
#include <optional>
#include <utility>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "data/kitti.hpp"
#include "data/pcd.hpp"
#include "data/sequence.hpp"
#include "odometry/preprocessing.hpp"
#include "odometry/rigidity.hpp"
#include "odometry/sequence_runner.hpp"
#include "ros_io/bag.hpp"

namespace glidr::eval {
namespace {

/// The methods before their deskew settings: dense, raw, NAME/INPUT.
std::vector<std::string> base_methods(const KittiSlamOptions& options) {
  std::vector<std::string> names = {"dense", "raw"};
  for (auto& name : model_input_names(options.models, options.slam_points)) names.push_back(std::move(name));
  return names;
}

odometry::Trajectory from(const odometry::Trajectory& poses, std::size_t first) {
  return odometry::Trajectory(poses.begin() + std::ptrdiff_t(first), poses.end());
}

}  // namespace

std::vector<std::string> kitti_slam_methods(const KittiSlamOptions& options) {
  std::vector<std::string> names;
  for (const auto& base : base_methods(options))
    for (bool deskew : options.deskew) names.push_back(deskew ? base + "+deskew" : base);
  return names;
}

SlamResult kitti_slam_evaluate(const KittiSlamOptions& options) {
  if (options.deskew.empty()) throw Error("kitti slam-eval: no deskew setting to run");
  const bool bag = ros_io::is_bag(options.sequence);
  std::optional<data::SequenceFiles> sequence;
  std::optional<ros_io::BagReader> reader;
  odometry::Trajectory truth;  // T_world_lidar; with no poses, the dense odometry's, as it goes
  std::size_t frames = 0;
  if (bag) {
    reader.emplace(options.sequence, options.topic);
    frames = reader->size();
  } else {
    sequence = data::open_sequence(options.sequence);
    if (!sequence->poses.empty()) truth = odometry::load_ground_truth(*sequence).poses;
    frames = sequence->frames();
  }
  const bool dense_reference = truth.empty();
  if (options.max_frames > 0) frames = std::min(frames, options.max_frames);
  if (frames < options.judge_from + 2) {
    fail(options.sequence, std::to_string(frames) + " frames, but odometry is judged from frame " +
                               std::to_string(options.judge_from) + " on and needs two frames there");
  }
  if (dense_reference)
    std::fprintf(stderr, "slam-eval: %s has no poses: the reference is the dense scans' own odometry\n",
                 options.sequence.c_str());
  if (!dense_reference) truth.resize(frames);
  // Made now, so that a picture folder that cannot be made fails before the run, not after it.
  std::optional<OutputFolder> png_folder;
  if (!options.png_dir.empty()) png_folder.emplace(options.png_dir);
  SlamModels models(options.models, options.threads, options.sensor);
  const auto& sparse = models.sparse();
  const auto bases = base_methods(options);
  const std::size_t settings = options.deskew.size();
  std::vector<odometry::OdometryPipeline> pipelines;  // [base * settings + setting]
  for (std::size_t b = 0; b < bases.size(); ++b) {
    for (bool deskew : options.deskew) {
      auto o = options.odometry;
      o.deskew = deskew;
      pipelines.emplace_back(o);
    }
  }
  std::vector<odometry::RigidityMeter> rigidity(bases.size());  // deskewing happens inside the odometry
  auto run = [&](std::size_t base, const SlamModels::Frame& input, std::size_t frame) {
    const auto points = odometry::to_points(input.points);
    const auto static_points = odometry::to_points(input.static_points);
    for (std::size_t s = 0; s < settings; ++s)
      input.register_with(pipelines[base * settings + s], points, static_points);
    if (base == 0 && dense_reference) truth.push_back(pipelines[0].poses().back());  // dense comes first
    if (frame >= options.judge_from) rigidity[base].add(odometry::to_points(input.all_points()), truth[frame]);
  };
  const std::string id = bag ? options.sequence.stem().string() : options.sequence.filename().string();
  Progress progress("slam-eval " + id, frames);
  ros_io::StampedScan message;
  for (std::size_t i = 0; i < frames; ++i) {
    const std::string name =
        bag ? options.sequence.string() + " message " + std::to_string(i) : sequence->scans[i].string();
    Scan scan;
    if (bag) {
      if (!reader->next(message)) fail(options.sequence, "ends before its message " + std::to_string(i));
      scan = std::move(message.points);
    } else {
      scan = data::read_scan(sequence->scans[i]);
    }
    run(0, {scan, {}}, i);
    std::string why;
    run(1, {naming(name, [&] { return data::sparse_scan_or_by_elevation(scan, sparse, why); }), {}}, i);
    if (!why.empty())
      std::fprintf(stderr, "slam-eval: warning: %s: projected by elevation (%s)\n", name.c_str(), why.c_str());
    std::size_t base = 2;
    for (const auto& input : naming(name, [&] { return models.slam_inputs(scan, options.slam_points); }))
      run(base++, input, i);
    progress.update(i + 1);
  }
  progress.finish();
  const auto judged = from(truth, options.judge_from);
  const auto names = kitti_slam_methods(options);
  SlamResult result;
  for (std::size_t m = 0; m < names.size(); ++m) {
    result[id][names[m]] = {odometry::score_trajectory(from(pipelines[m].poses(), options.judge_from), judged),
                            rigidity[m / settings].rigidity_m(), pipelines[m].empty_frames(),
                            pipelines[m].overruled_frames()};
  }
  if (!options.png_dir.empty()) {
    const std::string title =
        (dense_reference ? "Sequence " : "KITTI sequence ") + id + ", frames " + std::to_string(options.judge_from) +
        "-" + std::to_string(frames - 1) +
        (dense_reference ? ", aligned to the dense scans' odometry" : ", aligned to the ground truth");
    write_trajectories_png(options.png_dir / ("slam-" + id + ".png"), title, result[id], names, judged,
                           dense_reference ? "reference: dense odometry" : "ground truth");
  }
  if (png_folder) png_folder->keep();
  return result;
}

}  // namespace glidr::eval
