// glidr diagnose: BatchNorm norms, embedding ranks, validation L1 before and after BatchNorm
// recalibration, and whether the outputs follow their scans, of a trained checkpoint.
#include <iostream>

#include "commands.hpp"
#include "train/diagnose.hpp"

namespace glidr::cli {

void register_diagnose(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "diagnose",
      "Diagnostics of a trained model: BatchNorm norms, embedding ranks, val L1 before/after BN recalibration, "
      "output spread across scans against the targets' (a collapse), the mean scan's and the identity's L1");
  auto options = std::make_shared<train::DiagnoseOptions>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("--model", options->checkpoint, "Checkpoint")->required();
  cmd->add_option("--data", options->data, "Pair data (default: the data set it was trained on)");
  cmd->add_option("--val-frames", options->val_frames, "Validation frames (0: all)")->capture_default_str();
  cmd->add_option("--calibration-frames", options->calibration_frames, "Training frames of the recalibration")
      ->capture_default_str();
  cmd->add_option("--rank-frames", options->rank_frames, "Validation frames for the effective ranks")
      ->capture_default_str();
  cmd->add_option("--threads", options->threads, "Threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", *json, "Print JSON");
  cmd->callback([=] {
    if (options->val_frames < 0 || options->calibration_frames < 1 || options->rank_frames < 1) {
      throw CLI::ValidationError("--val-frames/--calibration-frames/--rank-frames", "must be positive");
    }
    const auto d = train::diagnose(*options);
    if (*json) {
      std::cout << train::to_json(d).dump() << "\n";
      return;
    }
    std::printf(
        "val L1 %.4g (saved statistics), %.4g (recalibrated over %lld training frames), %lld validation frames\n",
        d.val_l1, d.val_l1_calibrated, (long long)d.calibration_frames, (long long)d.val_frames);
    const auto& o = d.outputs;
    std::printf(
        "outputs vary %.3g m from scan to scan (targets %.3g m); val L1 against the mean scan's %.4g and the "
        "identity's %.4g\n",
        o.output_spread, o.target_spread, o.mean_scan_l1, o.identity_l1);
    if (o.false_returns >= 0)
      std::printf("return head: %.1f %% of the nodes without a static return called one, %.1f %% with one missed\n",
                  100 * o.false_returns, 100 * o.missed_returns);
    for (const auto& b : d.batchnorm)
      std::printf("%-12s %4d channels  |gamma| %.4g  |beta| %.4g\n", b.layer.c_str(), b.channels, b.scale_norm,
                  b.shift_norm);
    for (const auto& e : d.embeddings)
      std::printf("%-14s %4d channels  effective rank %.4g  RMS spread %.4g (%lld nodes)\n", e.name.c_str(), e.channels,
                  e.effective_rank, e.rms_spread, (long long)e.nodes);
  });
}

}  // namespace glidr::cli
