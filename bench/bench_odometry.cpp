// The odometry on the three real KITTI frames: whole passes (dense 64 beams and 16 beams), and its
// parts on one frame pair (downsampling, map update, ICP). TBB uses every core.
#include <benchmark/benchmark.h>

#include "odometry/pipeline.hpp"
#include "bench/figures/workloads.hpp"

namespace {

using glidr::Points3d;

const std::vector<Points3d>& frames(int beam_stride) {
  static const std::vector<Points3d> dense = glidr::bench::load_frames(glidr::bench::kitti_sample_sequence(), 3, 1);
  static const std::vector<Points3d> sparse = glidr::bench::load_frames(glidr::bench::kitti_sample_sequence(), 3, 4);
  return beam_stride > 1 ? sparse : dense;
}

/// One pass over frames 0, 1, 2 with a fresh pipeline; the rate counts frames 1 and 2.
void BM_OdometryPass(benchmark::State& state) {
  const auto& f = frames(int(state.range(0)));
  for (auto _ : state) {
    glidr::odometry::OdometryPipeline pipeline;
    state.PauseTiming();
    pipeline.register_frame(f[0]);  // seeds the map: not timed
    state.ResumeTiming();
    for (std::size_t i = 1; i < f.size(); ++i) benchmark::DoNotOptimize(pipeline.register_frame(f[i]));
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(double(state.iterations() * (f.size() - 1)), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OdometryPass)->Arg(1)->Arg(4)->ArgName("beam_stride")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_VoxelDownsampleFrame(benchmark::State& state) {
  const Points3d cropped = glidr::odometry::range_filter(frames(1)[0], 5.0, 100.0);
  for (auto _ : state) {
    const Points3d map_frame = glidr::odometry::voxel_downsample(cropped, 0.5);
    benchmark::DoNotOptimize(glidr::odometry::voxel_downsample(map_frame, 1.5));
  }
}
BENCHMARK(BM_VoxelDownsampleFrame)->Unit(benchmark::kMillisecond);

void BM_MapUpdate(benchmark::State& state) {
  const Points3d map_frame = glidr::odometry::voxel_downsample(glidr::odometry::range_filter(frames(1)[0], 5.0, 100.0), 0.5);
  for (auto _ : state) {
    glidr::odometry::VoxelHashMap map(1.0, 20);
    map.add_points(map_frame);
    map.remove_far_from(Eigen::Vector3d::Zero(), 100.0);
    benchmark::DoNotOptimize(map.points());
  }
}
BENCHMARK(BM_MapUpdate)->Unit(benchmark::kMillisecond);

/// ICP of frame 1 against the map of frame 0, from the identity (sigma 2 m, as for a second frame).
void BM_RegisterSecondFrame(benchmark::State& state) {
  const auto& f = frames(1);
  glidr::odometry::VoxelHashMap map(1.0, 20);
  map.add_points(glidr::odometry::voxel_downsample(glidr::odometry::range_filter(f[0], 5.0, 100.0), 0.5));
  const Points3d source = glidr::odometry::voxel_downsample(
      glidr::odometry::voxel_downsample(glidr::odometry::range_filter(f[1], 5.0, 100.0), 0.5), 1.5);
  int iterations = 0;
  for (auto _ : state) {
    const auto result = glidr::odometry::align_points_to_map(source, map, Eigen::Matrix4d::Identity(), 6.0, 2.0);
    iterations = result.iterations;
    benchmark::DoNotOptimize(result);
  }
  state.counters["iterations"] = iterations;
  state.counters["source_points"] = double(source.size());
}
BENCHMARK(BM_RegisterSecondFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
