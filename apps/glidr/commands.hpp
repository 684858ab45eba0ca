#pragma once
// Each glidr subcommand registers itself on the root CLI11 app. A command's callback throws
// glidr::Error for failures (exit 1) and CLI::ValidationError for bad usage (exit 2).
#include <CLI/CLI.hpp>

namespace glidr::cli {

void register_info(CLI::App& app);
void register_project(CLI::App& app);
void register_convert(CLI::App& app);
void register_bench(CLI::App& app);
void register_simulate(CLI::App& app);
void register_pairs(CLI::App& app);
void register_train(CLI::App& app);      // GLIDR_HAS_TORCH builds only
void register_diagnose(CLI::App& app);   // GLIDR_HAS_TORCH builds only
void register_export(CLI::App& app);     // GLIDR_HAS_TORCH builds only
void register_augment(CLI::App& app);    // GLIDR_HAS_TORCH builds only
void register_eval(CLI::App& app);       // GLIDR_HAS_TORCH builds only
void register_slam_eval(CLI::App& app);  // GLIDR_HAS_TORCH builds only
void register_ros(CLI::App& app);        // GLIDR_HAS_TORCH builds only
void register_odometry(CLI::App& app);
void register_view(CLI::App& app);

}  // namespace glidr::cli
