#include "odometry/rate.hpp"

#include <chrono>

#include "core/error.hpp"
#include "data/projection.hpp"
#include "data/sequence.hpp"

namespace glidr::odometry {

OdometryRate measure_odometry_rate(const std::vector<Points3d>& frames, int passes, const OdometryOptions& config) {
  if (frames.size() < 2 || passes < 1) throw Error("measure_odometry_rate: needs 2 frames and 1 pass");
  OdometryRate rate;
  double seconds = 0.0, iterations = 0.0;
  for (int pass = 0; pass < passes; ++pass) {
    OdometryPipeline pipeline(config);
    pipeline.register_frame(frames.front());
    for (std::size_t i = 1; i < frames.size(); ++i) {
      const auto start = std::chrono::steady_clock::now();
      iterations += pipeline.register_frame(frames[i]).iterations;
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ++rate.frames;
    }
  }
  rate.hz = double(rate.frames) / seconds;
  rate.ms_per_frame = 1e3 * seconds / double(rate.frames);
  rate.mean_iterations = iterations / double(rate.frames);
  return rate;
}

std::vector<Points3d> load_frames(const std::filesystem::path& sequence_dir, std::size_t max_frames, int beam_stride) {
  const data::SequenceFiles seq = data::open_sequence(sequence_dir);
  data::ImageOptions sparse;
  sparse.beam_stride = beam_stride;
  std::vector<Points3d> frames;
  for (std::size_t i = 0; i < seq.frames() && i < max_frames; ++i) {
    const Scan scan = data::read_bin(seq.scans[i]);
    frames.push_back(to_points(data::sparse_scan(scan, sparse)));
  }
  return frames;
}

}  // namespace glidr::odometry
