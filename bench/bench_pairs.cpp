// Paired-scan generation for one real 124k-point SemanticKITTI frame, one core (in memory).
#include <benchmark/benchmark.h>

#include "data/kitti.hpp"
#include "pairs/pairs.hpp"

namespace {

const std::filesystem::path kSequence = std::filesystem::path(GLIDR_SHARED_DIR) / "data/kitti-00-sample/sequences/00";

void BM_MakePair(benchmark::State& state) {
  const auto scan = glidr::data::read_bin(kSequence / "velodyne/000000.bin");
  const auto labels = glidr::data::read_labels(kSequence / "labels/000000.label", (long long)scan.size());
  const glidr::pairs::PairOptions options;
  for (auto _ : state) benchmark::DoNotOptimize(glidr::pairs::make_pair(scan, labels, options));
}
BENCHMARK(BM_MakePair)->Unit(benchmark::kMillisecond);

}  // namespace
