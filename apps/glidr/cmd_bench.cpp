// glidr bench: the project's performance figures, measured in one process, as one JSON object
// (the workloads of bench/figures, which the Google Benchmark targets run too).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <iostream>

#include "bench/figures/workloads.hpp"
#include "commands.hpp"
#ifdef GLIDR_HAS_TORCH
#include "bench/figures/model_workloads.hpp"
#endif

namespace glidr::cli {

void register_bench(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "Run the performance benchmarks and print their figures");
  auto as_json = std::make_shared<bool>(false);
  auto repeats = std::make_shared<int>(50);
  cmd->add_flag("--json", *as_json, "Print one JSON object");
  cmd->add_option("--repeats", *repeats, "Timed repetitions per figure (median reported)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->callback([=] {
    nlohmann::json figures = bench::core_figures(*repeats);
#ifdef GLIDR_HAS_TORCH
    figures.update(bench::model_figures(std::max(3, *repeats / 5)));
    figures.update(bench::ddp_figures(std::filesystem::read_symlink("/proc/self/exe")));
    std::cerr << "bench: ros_latency_ms ...\n";
    figures.update(bench::ros_figures(std::filesystem::read_symlink("/proc/self/exe")));
#endif
    if (*as_json) {
      std::cout << figures.dump() << "\n";
    } else {
      for (const auto& [name, value] : figures.items()) std::cout << name << ": " << value.dump() << "\n";
    }
  });
}

}  // namespace glidr::cli
