#include "bench/figures/workloads.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <random>

#include "core/error.hpp"
#include "data/kitti.hpp"
#include "data/projection.hpp"
#include "data/sequence.hpp"
#include "pairs/pairs.hpp"
#include "sim/ego.hpp"
#include "sim/raycaster.hpp"
#include "sim/simulate.hpp"

namespace glidr::bench {

double median_ms(const std::function<void()>& work, int repeats) {
  work();
  std::vector<double> times;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    work();
    times.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  std::nth_element(times.begin(), times.begin() + repeats / 2, times.end());
  return times[std::size_t(repeats / 2)];
}

std::filesystem::path shared_dir() {
  if (const char* env = std::getenv("GLIDR_SHARED")) return env;
  return GLIDR_DEFAULT_SHARED_DIR;
}

std::filesystem::path kitti_sample_sequence() { return shared_dir() / "data" / "kitti-00-sample" / "sequences" / "00"; }
std::filesystem::path kitti_sample_scan() { return kitti_sample_sequence() / "velodyne" / "000000.bin"; }

Workload preprocess_workload() {
  const auto path = kitti_sample_scan();
  const auto options = data::ImageOptions::sparse("hdl64-rings");  // `glidr augment`'s default for raw KITTI scans
  auto sink = std::make_shared<int>(0);
  return {[=] { *sink += data::project_image(data::read_bin(path), nullptr, options).image.returns(); }, {}};
}

Workload pairs_workload() {
  auto points = std::make_shared<Scan>(data::read_bin(kitti_sample_scan()));
  auto labels = std::make_shared<std::vector<std::uint32_t>>(
      data::read_labels(kitti_sample_sequence() / "labels" / "000000.label", (long long)points->size()));
  return {[=] { pairs::make_pair(*points, *labels, pairs::PairOptions{}); }, {}};
}

Workload simulator_workload() {
  const sim::Preset preset = sim::make_preset("town-tiny", 0);
  auto town = std::make_shared<sim::Town>(sim::generate_town(preset.town, preset.sequences[0].town_seed));
  std::mt19937_64 rng(1);
  const sim::EgoDrive ego = sim::drive(*town, 1, 1.73f, rng);
  auto caster = std::make_shared<sim::RayCaster>(*town);
  caster->set_time(0, ego.T_world_lidar[0].block<2, 1>(0, 3).cast<float>());
  auto lidar = std::make_shared<sim::LidarModel>(sim::lidar_model("hdl64"));
  auto frame = std::make_shared<sim::FramePair>();
  const Eigen::Matrix4d pose = ego.T_world_lidar[0];
  Workload w{[=] { caster->cast(*lidar, pose, 1, *frame); }, {}};
  w.run();
  w.facts["rays"] = 2.0 * double(frame->rays());  // the static and the movable scene, per pixel
  return w;
}

std::vector<Points3d> load_frames(const std::filesystem::path& sequence, std::size_t max_frames, int beam_stride) {
  const data::SequenceFiles seq = data::open_sequence(sequence);
  data::ImageOptions sparse;
  sparse.beam_stride = beam_stride;
  std::vector<Points3d> frames;
  for (std::size_t i = 0; i < seq.frames() && i < max_frames; ++i)
    frames.push_back(odometry::to_points(data::sparse_scan(data::read_bin(seq.scans[i]), sparse)));
  return frames;
}

OdometryRate measure_odometry_rate(const std::vector<Points3d>& frames, int passes, const odometry::OdometryOptions& options) {
  if (frames.size() < 2 || passes < 1) throw Error("measure_odometry_rate: needs 2 frames and 1 pass");
  OdometryRate rate;
  double seconds = 0.0, iterations = 0.0;
  for (int pass = 0; pass < passes; ++pass) {
    odometry::OdometryPipeline pipeline(options);
    pipeline.register_frame(frames.front());
    for (std::size_t i = 1; i < frames.size(); ++i) {
      const auto start = std::chrono::steady_clock::now();
      iterations += pipeline.register_frame(frames[i]).iterations;
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ++rate.frames;
    }
  }
  rate.hz = double(rate.frames) / seconds;
  rate.mean_iterations = iterations / double(rate.frames);
  return rate;
}

nlohmann::json core_figures(int repeats) {
  nlohmann::json figures;
  std::cerr << "bench: preprocess_ms ...\n";
  figures["preprocess_ms"] = median_ms(preprocess_workload().run, repeats);
  std::cerr << "bench: pairs_ms ...\n";
  figures["pairs_ms"] = median_ms(pairs_workload().run, repeats);
  // The 3 real frames registered in order, a fresh pipeline each of `repeats` passes (both cores).
  for (const auto& [name, beam_stride] : {std::pair{"odometry_hz_dense", 1}, std::pair{"odometry_hz_sparse", 4}}) {
    std::cerr << "bench: " << name << " ...\n";
    figures[name] = measure_odometry_rate(load_frames(kitti_sample_sequence(), 3, beam_stride), repeats).hz;
  }
  std::cerr << "bench: sim_rays_per_s ...\n";
  const auto sim = simulator_workload();
  const double ms = median_ms(sim.run, repeats);
  figures["sim_pair_ms"] = ms;
  figures["sim_rays_per_s"] = sim.facts["rays"].get<double>() / (ms / 1000.0);
  return figures;
}

}  // namespace glidr::bench
