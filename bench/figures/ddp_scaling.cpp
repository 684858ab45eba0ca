// ddp_scaling_2x1 and ddp_allreduce_ms (issue 18): `glidr train` on a town-tiny data set as one
// process of one thread and as two ranks of one thread each (--nproc 2), at the same global batch
// of 8, each a fresh process of the given binary. Throughput is the trainer's own scans/s over the
// epoch (neither start-up nor validation); the pair of runs is measured twice, alternating, and
// each configuration's best kept.
#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "bench/figures/model_workloads.hpp"
#include "sim/simulate.hpp"

namespace glidr::bench {
namespace {

/// `glidr train ... --json` with `extra`; its JSON, or null when it failed.
nlohmann::json train_once(const std::filesystem::path& glidr, const std::filesystem::path& data, const std::filesystem::path& out,
                          const std::string& extra) {
  std::filesystem::remove_all(out);
  const std::string command = "'" + glidr.string() + "' train --data '" + data.string() + "' --out '" + out.string() +
                              "' --epochs 1 --batch 8 --max-train 32 --max-val 1 --threads 1 --seed 0 --json " + extra + " 2>/dev/null";
  std::string text;
  if (std::FILE* pipe = ::popen(command.c_str(), "r")) {
    char buffer[4096];
    while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) text.append(buffer, n);
    if (::pclose(pipe) != 0) return nullptr;
  }
  try {
    return nlohmann::json::parse(text);
  } catch (const std::exception&) {
    return nullptr;
  }
}

}  // namespace

nlohmann::json ddp_figures(const std::filesystem::path& glidr) {
  nlohmann::json figures = {{"ddp_scaling_2x1", nullptr}, {"ddp_allreduce_ms", nullptr}};
  const auto root = std::filesystem::temp_directory_path() / ("glidr-bench-ddp-" + std::to_string(::getpid()));
  sim::SimulateOptions sim;
  sim.out = root / "data";
  sim.sequences = 3;
  sim.frames = 24;
  std::cerr << "bench: ddp_scaling_2x1 (simulating its data) ...\n";
  sim::simulate(sim);
  double one = 0, two = 0, allreduce = 0;
  for (int round = 0; round < 2; ++round) {
    const auto single = train_once(glidr, root / "data", root / "one", "");
    const auto group = train_once(glidr, root / "data", root / "two", "--nproc 2");
    if (single.is_null() || group.is_null()) {
      std::cerr << "bench: ddp_scaling_2x1: a training run failed\n";
      std::filesystem::remove_all(root);
      return figures;
    }
    one = std::max(one, single["last"]["scans_per_s"].get<double>());
    const double rate = group["last"]["scans_per_s"].get<double>();
    if (rate > two) allreduce = group["allreduce_ms"].get<double>();
    two = std::max(two, rate);
  }
  std::filesystem::remove_all(root);
  figures["ddp_scaling_2x1"] = two / one;
  figures["ddp_allreduce_ms"] = allreduce;
  figures["ddp_scans_per_s_1x1"] = one;
  figures["ddp_scans_per_s_2x1"] = two;
  return figures;
}

}  // namespace glidr::bench
