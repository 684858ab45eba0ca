#pragma once
// The figures of `glidr bench` beyond preprocessing and odometry, each measured in this process.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>

namespace glidr::cli {

/// Median wall time of `repeats` calls of `work` in milliseconds, after one warm-up call.
double median_ms(const std::function<void()>& work, int repeats);

/// sim_pair_ms, sim_rays_per_s: one 64 x 1024 dynamic/static pair in the town-tiny town.
void add_simulator_figures(nlohmann::json& figures, int repeats);

/// infer_ms, infer_floor_ratio, h0_ms, h0_speedup_vs_gudhi, train_scans_per_s (Torch builds).
void add_model_figures(nlohmann::json& figures, int repeats);

/// augment_ms (read, project, infer, mask, write the real scan) with `checkpoint`, and emd_ms.
void add_augment_figures(nlohmann::json& figures, const std::filesystem::path& checkpoint, int repeats);

}  // namespace glidr::cli
