// ddp_scaling_2x1 and ddp_allreduce_ms (issue 18): `glidr train` on a town-tiny data set as one
// process of one thread and as two ranks of one thread each (--nproc 2), at the same global batch
// of 8 (the paper's recipe, as first measured), each a fresh process of the given binary. Throughput is the trainer's own scans/s over the
// epoch (neither start-up nor validation); five pairs of runs, back to back and their order
// alternating, give the median of their ratios (and each pair's, ddp_scaling_2x1_pairs).
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <vector>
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
                              "' --recipe paper --epochs 1 --batch 8 --max-train 32 --max-val 1 --threads 1 --seed 0 --json " + extra + " 2>/dev/null";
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
  // Interleaved pairs, their order alternating, the figure the median of the pairs' ratios: a
  // machine whose speed drifts moves both runs of a pair alike (a best-of-each ratio drifted by a
  // third across runs of the same code).
  constexpr int kPairs = 5;
  std::vector<double> ratios, ones, twos, allreduces;
  for (int pair = 0; pair < kPairs; ++pair) {
    nlohmann::json single, group;
    for (int k = 0; k < 2; ++k) {
      if ((k == 0) == (pair % 2 == 0))
        single = train_once(glidr, root / "data", root / "one", "");
      else
        group = train_once(glidr, root / "data", root / "two", "--nproc 2");
    }
    if (single.is_null() || group.is_null()) {
      std::cerr << "bench: ddp_scaling_2x1: a training run failed\n";
      std::filesystem::remove_all(root);
      return figures;
    }
    ones.push_back(single["last"]["scans_per_s"].get<double>());
    twos.push_back(group["last"]["scans_per_s"].get<double>());
    allreduces.push_back(group["allreduce_ms"].get<double>());
    ratios.push_back(twos.back() / ones.back());
  }
  std::filesystem::remove_all(root);
  // The median pair: its ratio is the figure, and its own rates and all-reduce stand beside it.
  std::vector<std::size_t> order(ratios.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return ratios[a] < ratios[b]; });
  const std::size_t m = order[order.size() / 2];
  figures["ddp_scaling_2x1"] = ratios[m];
  figures["ddp_scaling_2x1_pairs"] = ratios;
  figures["ddp_allreduce_ms"] = allreduces[m];
  figures["ddp_scans_per_s_1x1"] = ones[m];
  figures["ddp_scans_per_s_2x1"] = twos[m];
  return figures;
}

}  // namespace glidr::bench
