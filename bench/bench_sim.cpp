// The simulator: one 64 x 1024 dynamic/static pair in a town-tiny town (TBB over the beams), the
// workload of `glidr bench`'s sim_rays_per_s.
#include <benchmark/benchmark.h>

#include "bench/figures/workloads.hpp"

namespace {

void BM_SimulatePair(benchmark::State& state) {
  const auto work = glidr::bench::simulator_workload();
  for (auto _ : state) work.run();
  state.counters["rays_per_s"] = benchmark::Counter(work.facts["rays"].get<double>() * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulatePair)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
