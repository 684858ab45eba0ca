#pragma once
// How the Torch-linked programs use the cores. Measured on this 2-core machine: OpenMP threads
// of Torch's intra-op pool spinning beside OpenBLAS's own threads halve the speed of every
// matrix product (2048 x 256 Gram: 13.5 ms alone, 24-50 ms mixed), and OpenBLAS's threads,
// which spin after each product, slow TBB's in the same way. So there is one pool: TBB's,
// limited to `threads`. Torch's intra-op pool and OpenBLAS run single-threaded inside it, and
// the heavy work is split into tasks (blocks of kNN rows, the scans of a batch).
#include <memory>

namespace glidr::model {

class ComputeThreads {
 public:
  /// `threads` <= 0: all cores. Lives as long as the limit should hold.
  explicit ComputeThreads(int threads);
  ~ComputeThreads();
  int count() const { return threads_; }

 private:
  int threads_;
  std::shared_ptr<void> tbb_limit_;
};

}  // namespace glidr::model
