#pragma once
// The five reconstruction metrics of one evaluation, scan by scan, averaged over scans.
//
// variant "paper": the supplementary's definitions on the pixels of the evaluation mask (a return
// in both the input and the target, the pixels the loss looks at): CD, EMD (certified within
// 1e-4), JSD over 1 m cells, MMD with a Gaussian kernel (sigma 1 m), RMSE per corresponding point.
// variant "authors-code": the authors' released code on whole images (authors_metrics.hpp); its
// MMD is computed per batch of `mmd_batch` scans.
// All in metres.
#include <cstdint>
#include <string>
#include <vector>

#include "metrics/authors_metrics.hpp"
#include "metrics/emd.hpp"

namespace glidr::metrics {

enum class Variant { Paper, AuthorsCode };
Variant parse_variant(const std::string& name);  // "paper" or "authors-code"
std::string variant_name(Variant variant);

struct MetricOptions {
  Variant variant = Variant::Paper;
  double jsd_cell = 1.0;   // metres (paper)
  double mmd_sigma = 1.0;  // metres (paper)
  int mmd_batch = 8;       // scans (authors-code)
  bool with_emd = true;    // EMD is the slow one
  EmdOptions emd;
};

struct MetricValues {
  double cd = 0, emd = 0, jsd = 0, mmd = 0, rmse = 0;
};

class MetricAccumulator {
 public:
  explicit MetricAccumulator(MetricOptions options) : options_(std::move(options)) {}
  /// One scan: output and target node images [H * W, 3] metres; `valid` [H * W] the evaluation
  /// mask (used by the paper variant).
  void add(const NodeImageView& output, const NodeImageView& target, const std::vector<std::uint8_t>& valid);
  /// A batch of scans, as add() one by one (the same values, in the same order), the paper
  /// variant's scans computed in parallel.
  void add_batch(const std::vector<NodeImageView>& outputs, const std::vector<NodeImageView>& targets,
                 const std::vector<std::vector<std::uint8_t>>& valids);
  /// Means over the scans added; MMD of a partial last batch included.
  MetricValues finish();
  std::int64_t scans() const { return scans_; }
  /// Each scan's values, in the order added (the paper variant; empty for authors-code, whose MMD
  /// is a batch's): what a paired bootstrap over scans resamples.
  const std::vector<MetricValues>& per_scan() const { return per_scan_; }

 private:
  void flush_mmd_batch();
  void add_values(const MetricValues& scan);  // one scan of the paper variant

  MetricOptions options_;
  MetricValues sum_;
  std::vector<MetricValues> per_scan_;
  std::int64_t scans_ = 0, mmd_batches_ = 0;
  double mmd_sum_ = 0;
  int batch_height_ = 0, batch_width_ = 0;
  std::vector<std::vector<float>> batch_outputs_, batch_targets_;  // copies, for the batch MMD
};

}  // namespace glidr::metrics
