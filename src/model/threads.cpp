#include "model/threads.hpp"

#include <ATen/Parallel.h>
#include <cblas.h>
#include <tbb/global_control.h>

#include <string>
#include <thread>

#include "core/error.hpp"

namespace glidr::model {

ComputeThreads::ComputeThreads(int threads)
    : threads_(threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()))) {
  if (threads < 0) throw Error("threads must be 0 (all cores) or more, not " + std::to_string(threads));
  at::set_num_threads(1);
  openblas_set_num_threads(1);
  tbb_limit_ =
      std::make_shared<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(threads_));
}

ComputeThreads::~ComputeThreads() = default;

}  // namespace glidr::model
