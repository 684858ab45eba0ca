#pragma once
// Evaluation of augmentation models on a paired split (dynamic input, static target), as in the
// paper's Table 1: CD, JSD, MMD, RMSE and EMD (metrics/scan_metrics.hpp) per setting (the input
// image size: "sparse" 16 x 128, "dense" 64 x 128, else "HxW"), for every model and for the
// `identity` baseline (the input returned unchanged), plus the quality of the dynamic mask.
// On request also `target`, the static target itself: the metrics' zero and the best mask the
// mask method can make from a perfect augmentation (a check of the mask, not a method).
//
// Ground truth of the mask on pairs: an input pixel's point is dynamic when it is not part of the
// static scene there: the static target has no return at the pixel, or its point is more than
// `changed_m` farther along the ray (the input point occludes it, as a car does). Predicted:
// mask/dynamic_mask.hpp on the input's points at their pixels.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "mask/dynamic_mask.hpp"
#include "mask/mask_quality.hpp"
#include "metrics/scan_metrics.hpp"

namespace glidr::eval {

struct ModelSpec {
  std::string name;
  std::filesystem::path checkpoint;
};

/// "NAME=CKPT,NAME=CKPT"; throws Error on a malformed list or a repeated name.
std::vector<ModelSpec> parse_model_list(const std::string& list);

struct EvalOptions {
  std::filesystem::path split_dir;  // a pair data set (data/pair_dataset.hpp)
  std::vector<ModelSpec> models;
  metrics::MetricOptions metrics;
  /// On the sparse image's own nodes, without the object voting (made for raw scans, whose points
  /// its voxels connect; the 16 x 128 nodes are metres apart), as in the paper.
  mask::MaskOptions mask = [] {
    mask::MaskOptions m;
    m.objects.rule = mask::ObjectRule::None;
    return m;
  }();
  double changed_m = 0.1;
  std::int64_t max_frames = 0;  // 0: all
  int batch = 8;
  int threads = 0;
  bool with_target = false;
  bool per_scan = false;         // to_json adds every scan's metrics and mask counts
  int height = 16, width = 128;  // the setting of identity and target when no model is given
};

struct MethodResult {
  metrics::MetricValues values;
  mask::MaskQuality mask;
  /// Scan by scan (paper metrics only), in the split's order: for paired comparisons.
  std::vector<metrics::MetricValues> per_scan;
  std::vector<mask::MaskQuality> mask_per_scan;
  std::int64_t frames = 0;
  double infer_ms = 0;  // per scan, batched
};

/// setting -> method -> result.
using EvalResult = std::map<std::string, std::map<std::string, MethodResult>>;

/// Progress on stderr. Fails with one line when the split is empty, a checkpoint is unreadable or
/// the data's image does not divide into a model's input size.
EvalResult evaluate(const EvalOptions& options);

/// {"variant": .., "frames": .., SETTING: {"methods": {NAME: {cd, emd, jsd, mmd, rmse, mask_precision,
/// mask_recall, mask_iou, infer_ms}}}}.
nlohmann::json to_json(const EvalResult& result, const EvalOptions& options);

/// Table-1-style Markdown: methods by rows, each metric by setting columns; then mask quality.
std::string to_markdown(const EvalResult& result, const EvalOptions& options);

}  // namespace glidr::eval
