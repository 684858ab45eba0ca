#pragma once
// How fast the pipeline runs: the figure behind `glidr bench`'s odometry_hz_dense/_sparse and
// bench_odometry. Frames are registered in order, `passes` times, each pass with a fresh pipeline.
// The first frame of a pass only seeds the map, so the rate counts (and times) the frames after it:
// preprocessing, registration and map update, with the scans already in memory.
#include <cstddef>
#include <filesystem>
#include <vector>

#include "odometry/pipeline.hpp"

namespace glidr::odometry {

struct OdometryRate {
  double hz = 0.0;            // registered frames per second
  double ms_per_frame = 0.0;  // 1000 / hz
  std::size_t frames = 0;     // registered frames timed
  double mean_iterations = 0.0;
};

/// Needs at least two frames and one pass.
OdometryRate measure_odometry_rate(const std::vector<Points3d>& frames, int passes, const OdometryOptions& config = {});

/// The scans of a sequence's velodyne/ folder (the first `max_frames`), each thinned to every
/// `beam_stride`-th beam through the HDL-64E projection when beam_stride > 1 (4: 16 beams).
std::vector<Points3d> load_frames(const std::filesystem::path& sequence_dir, std::size_t max_frames, int beam_stride);

}  // namespace glidr::odometry
