// The metrics on scan-sized sets: the real KITTI frames 0 and 1, sparsified to 16 x 128, on the
// pixels that have a return in both (about 1,900 points, metres); BM_Emd and BM_MmdGaussian also at
// 64 x 128.
#include <benchmark/benchmark.h>

#include "bench/figures/workloads.hpp"
#include "data/kitti.hpp"
#include "data/projection.hpp"
#include "metrics/emd.hpp"
#include "metrics/point_metrics.hpp"

namespace {

struct ScanPair {
  glidr::Points3f a, b;
};

/// beam_stride 4: the sparse 16 x 128 image; 1: the dense 64 x 128 one (about 7,000 points).
ScanPair scan_pair(int beam_stride = glidr::data::kSparseBeamStride) {
  const auto dir = glidr::bench::kitti_sample_sequence() / "velodyne";
  auto options = glidr::data::ImageOptions::sparse();
  options.beam_stride = beam_stride;
  const auto i0 = glidr::data::project_image(glidr::data::read_bin(dir / "000000.bin"), nullptr, options).image;
  const auto i1 = glidr::data::project_image(glidr::data::read_bin(dir / "000001.bin"), nullptr, options).image;
  ScanPair pair;
  for (int p = 0; p < i0.pixels(); ++p) {
    if (!i0.has_return(p) || !i1.has_return(p)) continue;
    pair.a.emplace_back(i0.x[p], i0.y[p], i0.z[p]);
    pair.b.emplace_back(i1.x[p], i1.y[p], i1.z[p]);
  }
  return pair;
}

void BM_Emd(benchmark::State& state) {
  const auto pair = scan_pair(int(state.range(0)));
  glidr::metrics::EmdResult r;
  for (auto _ : state) benchmark::DoNotOptimize(r = glidr::metrics::emd(pair.a, pair.b));
  state.counters["points"] = double(pair.a.size());
  state.counters["bids"] = double(r.bids);
  state.counters["phases"] = r.phases;
  state.counters["gap"] = (r.cost - r.lower_bound) / r.cost;
}
BENCHMARK(BM_Emd)->ArgName("beam_stride")->Arg(4)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Chamfer(benchmark::State& state) {
  const auto pair = scan_pair();
  for (auto _ : state) benchmark::DoNotOptimize(glidr::metrics::chamfer(pair.a, pair.b));
}
BENCHMARK(BM_Chamfer)->Unit(benchmark::kMillisecond);

void BM_MmdGaussian(benchmark::State& state) {
  const auto pair = scan_pair(int(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(glidr::metrics::mmd_gaussian(pair.a, pair.b, 1.0));
}
BENCHMARK(BM_MmdGaussian)->ArgName("beam_stride")->Arg(4)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
