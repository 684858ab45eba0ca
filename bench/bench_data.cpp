// Preprocessing of the real 124k-point KITTI scan: read, project, sparsify (one core).
#include <benchmark/benchmark.h>

#include "bench/figures/workloads.hpp"
#include "data/kitti.hpp"
#include "data/projection.hpp"

namespace {

const std::filesystem::path kScan = glidr::bench::kitti_sample_scan();

void BM_ReadBin(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(glidr::data::read_bin(kScan));
}
BENCHMARK(BM_ReadBin)->Unit(benchmark::kMillisecond);

void BM_Project64x1024(benchmark::State& state) {
  const auto scan = glidr::data::read_bin(kScan);
  const auto sensor = glidr::data::sensor_profile("hdl64");
  for (auto _ : state) benchmark::DoNotOptimize(glidr::data::project(scan, nullptr, sensor));
  state.SetItemsProcessed(state.iterations() * std::int64_t(scan.size()));
}
BENCHMARK(BM_Project64x1024)->Unit(benchmark::kMillisecond);

/// The workload of `glidr bench`'s preprocess_ms.
void BM_Preprocess16x128(benchmark::State& state) {
  const auto work = glidr::bench::preprocess_workload();
  for (auto _ : state) work.run();
}
BENCHMARK(BM_Preprocess16x128)->Unit(benchmark::kMillisecond);

/// The same by elevation (`hdl64`): the rows from the point order cost the difference.
void BM_Preprocess16x128ByElevation(benchmark::State& state) {
  const auto path = glidr::bench::kitti_sample_scan();
  const auto options = glidr::data::ImageOptions::sparse("hdl64");
  for (auto _ : state) benchmark::DoNotOptimize(glidr::data::project_image(glidr::data::read_bin(path), nullptr, options).image.returns());
}
BENCHMARK(BM_Preprocess16x128ByElevation)->Unit(benchmark::kMillisecond);

}  // namespace
