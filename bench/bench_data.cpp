// Preprocessing of the real 124k-point KITTI scan: read, project, sparsify (one core).
#include <benchmark/benchmark.h>

#include "data/kitti.hpp"
#include "data/projection.hpp"

namespace {

const std::filesystem::path kScan =
    std::filesystem::path(GLIDR_SHARED_DIR) / "data/kitti-00-sample/sequences/00/velodyne/000000.bin";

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

void BM_Preprocess16x128(benchmark::State& state) {
  const auto options = glidr::data::ImageOptions::sparse();
  for (auto _ : state) benchmark::DoNotOptimize(glidr::data::project_image(glidr::data::read_bin(kScan), nullptr, options));
}
BENCHMARK(BM_Preprocess16x128)->Unit(benchmark::kMillisecond);

}  // namespace
