// Paired-scan generation for one real 124k-point SemanticKITTI frame, one core (in memory): the
// workload of `glidr bench`'s pairs_ms.
#include <benchmark/benchmark.h>

#include "bench/figures/workloads.hpp"

namespace {

void BM_MakePair(benchmark::State& state) {
  const auto work = glidr::bench::pairs_workload();
  for (auto _ : state) work.run();
}
BENCHMARK(BM_MakePair)->Unit(benchmark::kMillisecond);

}  // namespace
