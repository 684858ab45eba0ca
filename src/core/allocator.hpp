#pragma once
// Process-wide allocator tuning for programs that handle scans and tensors in a loop.

namespace glidr {

/// Keeps large freed blocks in the heap instead of returning them to the kernel: per-scan
/// buffers (2 MB scans, range images, tensors) are then reused without fresh page faults, which
/// otherwise cost more than the work itself (measured: 26 ms instead of 2.5 ms to preprocess a
/// scan; a dense training step three times slower). All threads share one arena, so that this
/// holds for the blocks TBB's workers allocate too. Call once at the start of main().
void keep_freed_memory_for_reuse();

}  // namespace glidr
