#pragma once
// The measured work behind every performance figure, shared by `glidr bench` (which times each
// workload in one process and prints the figures) and the Google Benchmark targets under bench/
// (which run the same workloads in their loops). A workload's setup is done when it is made;
// `run` is the part that is timed.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <vector>

#include "core/points.hpp"
#include "odometry/pipeline.hpp"

namespace glidr::bench {

struct Workload {
  std::function<void()> run;
  nlohmann::json facts;  // what the setup knows that a figure needs (sizes, counts)
};

/// Median wall time of `repeats` calls of `work` in milliseconds, after one warm-up call.
double median_ms(const std::function<void()>& work, int repeats);

/// The read-only reference data: $GLIDR_SHARED, else ../shared beside the source tree.
std::filesystem::path shared_dir();
std::filesystem::path kitti_sample_sequence();
std::filesystem::path kitti_sample_scan();  // frame 0: 124,668 points

/// Read + project (64 x 1024) + sparsify (16 x 128) of the real scan.
Workload preprocess_workload();
/// Paired-scan generation for the real labelled frame, in memory.
Workload pairs_workload();
/// One 64 x 1024 dynamic/static pair in a town-tiny town; facts: rays (two a pixel).
Workload simulator_workload();

/// The scans of a sequence's velodyne/ folder (the first `max_frames`), each thinned to every
/// `beam_stride`-th beam through the HDL-64E projection when beam_stride > 1 (4: 16 beams).
std::vector<Points3d> load_frames(const std::filesystem::path& sequence, std::size_t max_frames, int beam_stride);

struct OdometryRate {
  double hz = 0.0;            // registered frames per second
  std::size_t frames = 0;     // registered frames timed
  double mean_iterations = 0.0;
};
/// `frames` registered in order, `passes` times, each pass with a fresh pipeline; the first frame
/// of a pass only seeds the map, so the rate counts (and times) the frames after it. Needs at
/// least two frames and one pass.
OdometryRate measure_odometry_rate(const std::vector<Points3d>& frames, int passes, const odometry::OdometryOptions& options = {});

/// preprocess_ms, pairs_ms, odometry_hz_dense, odometry_hz_sparse, sim_pair_ms, sim_rays_per_s.
nlohmann::json core_figures(int repeats);

}  // namespace glidr::bench
