#include "core/allocator.hpp"

#include <malloc.h>

namespace glidr {

void keep_freed_memory_for_reuse() {
  // One arena: glibc gives each thread that allocates (TBB's workers) an arena of its own, whose
  // heaps cannot grow past 64 MB, so every larger block a worker asks for is mmap-ed and unmapped
  // again on free whatever the threshold below says: the tensors of a dense training step
  // (hundreds of MB each) were faulted in afresh on every step.
  mallopt(M_ARENA_MAX, 1);
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  // Never give the top of the heap back (-1: mallopt(3)): one dense step frees more than any
  // int-sized threshold at once, and the next step would fault all of it in again.
  mallopt(M_TRIM_THRESHOLD, -1);
}

}  // namespace glidr
