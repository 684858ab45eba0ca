// main() of every benchmark binary: the allocator tuning the glidr command uses, then the runner.
#include <benchmark/benchmark.h>

#include "core/allocator.hpp"

int main(int argc, char** argv) {
  glidr::keep_freed_memory_for_reuse();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
