// keep_freed_memory_for_reuse (core/allocator.hpp): a large block freed by a worker thread is
// reused by the next one without being faulted in again, the case that made a dense training step
// three times slower than its work (docs/RESULTS.md, issue 20).
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstdlib>
#include <cstring>
#include <thread>

#include "core/allocator.hpp"

namespace glidr {
namespace {

long minor_faults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

char* volatile escaped = nullptr;  // keeps the compiler from eliding the block

// One worker's scan-sized tensor: allocated, written, freed on a thread of its own.
void use_block_on_a_worker(std::size_t bytes) {
  std::thread worker([bytes] {
    auto* block = static_cast<char*>(std::malloc(bytes));
    ASSERT_NE(block, nullptr);
    std::memset(block, 1, bytes);
    escaped = block;
    std::free(escaped);
  });
  worker.join();
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define GLIDR_MALLOC_REPLACED 1  // the sanitizers bring their own allocator; mallopt does not reach it
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define GLIDR_MALLOC_REPLACED 1
#endif
#endif

TEST(Allocator, LargeBlockFreedOnAWorkerIsReusedWithoutPageFaults) {
#ifdef GLIDR_MALLOC_REPLACED
  GTEST_SKIP() << "sanitizer allocator";
#endif
  keep_freed_memory_for_reuse();
  constexpr std::size_t bytes = std::size_t{256} << 20;  // a dense step's tensor: 256 MB, 65,536 pages
  use_block_on_a_worker(bytes);                          // first touch: the heap grows
  const long before = minor_faults();
  use_block_on_a_worker(bytes);
  use_block_on_a_worker(bytes);
  // Unmapped and mapped again, each use faults in all 65,536 pages; reused, only stray ones.
  EXPECT_LT(minor_faults() - before, 2000);
}

}  // namespace
}  // namespace glidr
