// glidr bench: the project's performance figures, measured in one process, as one JSON object.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <functional>
#include <iostream>
#include <vector>

#include "bench_figures.hpp"
#include "commands.hpp"
#include "data/kitti.hpp"
#include "data/projection.hpp"
#include "odometry/rate.hpp"
#include "pairs/pairs.hpp"
#include "shared_data.hpp"

namespace glidr::cli {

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

namespace {

/// preprocess_ms: load + project (64 x 1024) + sparsify (16 x 128) of the real KITTI scan, one core.
double preprocess_ms(const std::filesystem::path& scan_path, int repeats) {
  const auto options = data::ImageOptions::sparse();
  volatile int sink = 0;
  return median_ms([&] { sink = sink + data::project_image(data::read_bin(scan_path), nullptr, options).image.returns(); },
                   repeats);
}

}  // namespace

void register_bench(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "Run the performance benchmarks and print their figures");
  auto as_json = std::make_shared<bool>(false);
  auto repeats = std::make_shared<int>(50);
  auto scan = std::make_shared<std::string>((kitti_sample_sequence() / "velodyne" / "000000.bin").string());
  cmd->add_flag("--json", *as_json, "Print one JSON object");
  cmd->add_option("--repeats", *repeats, "Timed repetitions per figure (median reported)")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--scan", *scan, "The real 124k-point scan to preprocess")->capture_default_str();
  cmd->callback([=] {
    nlohmann::json figures;
    std::cerr << "bench: preprocess_ms ...\n";
    figures["preprocess_ms"] = preprocess_ms(*scan, *repeats);
    std::cerr << "bench: pairs_ms ...\n";
    {  // pair generation for the real labelled frame, in memory, one core
      const auto points = data::read_bin(*scan);
      const auto labels = data::read_labels(kitti_sample_sequence() / "labels" / "000000.label", (long long)points.size());
      const pairs::PairOptions options;
      figures["pairs_ms"] = median_ms([&] { pairs::make_pair(points, labels, options); }, *repeats);
    }
    // odometry_hz_*: the 3 real frames registered in order, a fresh pipeline each of `repeats` passes (both cores).
    for (const auto& [name, beam_stride] : {std::pair{"odometry_hz_dense", 1}, std::pair{"odometry_hz_sparse", 4}}) {
      std::cerr << "bench: " << name << " ...\n";
      const auto frames = odometry::load_frames(kitti_sample_sequence(), 3, beam_stride);
      figures[name] = odometry::measure_odometry_rate(frames, *repeats).hz;
    }
    std::cerr << "bench: sim_rays_per_s ...\n";
    add_simulator_figures(figures, *repeats);
#ifdef GLIDR_HAS_TORCH
    add_model_figures(figures, std::max(3, *repeats / 5));
#endif
    if (*as_json) {
      std::cout << figures.dump() << "\n";
    } else {
      for (const auto& [name, value] : figures.items()) std::cout << name << ": " << value.dump() << "\n";
    }
  });
}

}  // namespace glidr::cli
