// py_augment_overhead_ms: what the Python module adds to one augmentation (issue 19). One Python
// process over the built module times Augmenter.augment and, back to back with each call, the C++
// call under it (Augmenter._raw_scan_ms, timed inside the module): the same checkpoint, scan,
// threads and moment, so that the machine's drift cancels.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "bench/figures/model_workloads.hpp"

namespace glidr::bench {

#if defined(GLIDR_PYTHON) && defined(GLIDR_PYTHON_PATH)
namespace {

// argv: checkpoint, scan, repeats. Prints the median over pairs of back-to-back calls (their order
// alternating) of augment()'s time minus the C++ call's, ms: steadier than a difference of medians.
constexpr const char* kScript = R"(import statistics, sys, time
import glidr
checkpoint, scan, repeats = sys.argv[1], sys.argv[2], int(sys.argv[3])
augmenter = glidr.Augmenter(model=checkpoint, threads=2)
points = glidr.read_bin(scan)
augmenter.augment(points)
def python_ms():
    start = time.perf_counter()
    augmenter.augment(points)
    return (time.perf_counter() - start) * 1e3
differences = []
for k in range(repeats):
    if k % 2:
        native = augmenter._raw_scan_ms(points)
        differences.append(python_ms() - native)
    else:
        python = python_ms()
        differences.append(python - augmenter._raw_scan_ms(points))
print(statistics.median(differences))
)";

}  // namespace

nlohmann::json python_overhead_ms(const std::filesystem::path& checkpoint, int repeats) {
  const auto script = std::filesystem::temp_directory_path() / ("glidr-bench-" + std::to_string(::getpid()) + ".py");
  std::ofstream(script) << kScript;
  const std::string command = std::string("PYTHONPATH='") + GLIDR_PYTHON_PATH + "' '" + GLIDR_PYTHON + "' '" + script.string() +
                              "' '" + checkpoint.string() + "' '" + kitti_sample_scan().string() + "' " + std::to_string(repeats);
  double overhead = 0;
  bool ok = false;
  if (std::FILE* pipe = ::popen(command.c_str(), "r")) {
    ok = std::fscanf(pipe, "%lf", &overhead) == 1;
    ok = ::pclose(pipe) == 0 && ok;
  }
  std::filesystem::remove(script);
  if (!ok) {
    std::cerr << "bench: py_augment_overhead_ms: the Python module did not run (" << GLIDR_PYTHON_PATH << ")\n";
    return nullptr;
  }
  return overhead;
}

#else

nlohmann::json python_overhead_ms(const std::filesystem::path&, int) {
  std::cerr << "bench: py_augment_overhead_ms: built without the Python module\n";
  return nullptr;
}

#endif

}  // namespace glidr::bench
