#include "metrics/scan_metrics.hpp"

#include <tbb/parallel_for.h>

#include "core/error.hpp"
#include "metrics/point_metrics.hpp"

namespace glidr::metrics {

Variant parse_variant(const std::string& name) {
  if (name == "paper") return Variant::Paper;
  if (name == "authors-code") return Variant::AuthorsCode;
  throw Error("unknown metric variant '" + name + "' (known: paper, authors-code)");
}

std::string variant_name(Variant variant) { return variant == Variant::Paper ? "paper" : "authors-code"; }

namespace {

void check_sizes(const NodeImageView& output, const NodeImageView& target, const std::vector<std::uint8_t>& valid) {
  if (output.height != target.height || output.width != target.width || std::int64_t(valid.size()) != output.nodes()) {
    throw Error("metrics: output, target and mask sizes disagree");
  }
}

/// The paper variant's values of one scan, on the pixels of `valid`.
MetricValues paper_values(const NodeImageView& output, const NodeImageView& target,
                          const std::vector<std::uint8_t>& valid, const MetricOptions& options) {
  Points3f a, b;
  for (std::int64_t p = 0; p < output.nodes(); ++p) {
    if (!valid[std::size_t(p)]) continue;
    a.emplace_back(output.xyz + 3 * p);
    b.emplace_back(target.xyz + 3 * p);
  }
  MetricValues scan;
  scan.cd = chamfer(a, b);
  scan.jsd = jsd_voxel(a, b, options.jsd_cell);
  scan.mmd = mmd_gaussian(a, b, options.mmd_sigma);
  scan.rmse = rmse(a, b);
  if (options.with_emd) scan.emd = emd(a, b, options.emd).cost;
  return scan;
}

}  // namespace

void MetricAccumulator::add(const NodeImageView& output, const NodeImageView& target,
                            const std::vector<std::uint8_t>& valid) {
  check_sizes(output, target, valid);
  if (options_.variant == Variant::Paper) return add_values(paper_values(output, target, valid, options_));
  ++scans_;
  sum_.cd += authors_chamfer(output, target);
  sum_.jsd += authors_jsd(output, target);
  sum_.rmse += authors_rmse(output, target);
  if (options_.with_emd) sum_.emd += authors_emd(output, target);
  batch_height_ = output.height;
  batch_width_ = output.width;
  batch_outputs_.emplace_back(output.xyz, output.xyz + 3 * output.nodes());
  batch_targets_.emplace_back(target.xyz, target.xyz + 3 * target.nodes());
  if (int(batch_outputs_.size()) == options_.mmd_batch) flush_mmd_batch();
}

void MetricAccumulator::add_batch(const std::vector<NodeImageView>& outputs, const std::vector<NodeImageView>& targets,
                                  const std::vector<std::vector<std::uint8_t>>& valids) {
  if (outputs.size() != targets.size() || outputs.size() != valids.size()) throw Error("metrics: batch sizes disagree");
  if (options_.variant == Variant::AuthorsCode) {
    for (std::size_t k = 0; k < outputs.size(); ++k) add(outputs[k], targets[k], valids[k]);
    return;
  }
  for (std::size_t k = 0; k < outputs.size(); ++k) check_sizes(outputs[k], targets[k], valids[k]);
  // Scans in parallel (the EMD is serial within a scan), added in order: the same sums as add()'s.
  std::vector<MetricValues> values(outputs.size());
  tbb::parallel_for(std::size_t(0), outputs.size(),
                    [&](std::size_t k) { values[k] = paper_values(outputs[k], targets[k], valids[k], options_); });
  for (const auto& v : values) add_values(v);
}

void MetricAccumulator::add_values(const MetricValues& scan) {
  ++scans_;
  sum_.cd += scan.cd;
  sum_.jsd += scan.jsd;
  sum_.mmd += scan.mmd;
  sum_.rmse += scan.rmse;
  sum_.emd += scan.emd;
  per_scan_.push_back(scan);
}

void MetricAccumulator::flush_mmd_batch() {
  if (batch_outputs_.empty()) return;
  std::vector<NodeImageView> outputs, targets;
  for (std::size_t k = 0; k < batch_outputs_.size(); ++k) {
    outputs.push_back({batch_outputs_[k].data(), nullptr, batch_height_, batch_width_});
    targets.push_back({batch_targets_[k].data(), nullptr, batch_height_, batch_width_});
  }
  mmd_sum_ += authors_mmd(outputs, targets);
  ++mmd_batches_;
  batch_outputs_.clear();
  batch_targets_.clear();
}

MetricValues MetricAccumulator::finish() {
  flush_mmd_batch();
  MetricValues mean;
  if (scans_ == 0) return mean;
  const double n = double(scans_);
  mean.cd = sum_.cd / n;
  mean.emd = sum_.emd / n;
  mean.jsd = sum_.jsd / n;
  mean.rmse = sum_.rmse / n;
  mean.mmd =
      options_.variant == Variant::AuthorsCode ? (mmd_batches_ ? mmd_sum_ / double(mmd_batches_) : 0) : sum_.mmd / n;
  return mean;
}

}  // namespace glidr::metrics
