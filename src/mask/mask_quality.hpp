#pragma once
// Quality of a dynamic mask against SemanticKITTI labels: a point is truly dynamic when its class
// is movable (data/semantic_kitti.hpp). Counts add up over frames (micro-average); unlabelled
// mask points count as predicted static.
#include <cstdint>
#include <vector>

namespace glidr::mask {

struct MaskQuality {
  std::int64_t true_positive = 0, false_positive = 0, false_negative = 0, points = 0;
  void add(const std::vector<std::uint32_t>& mask_labels, const std::vector<std::uint32_t>& semantic_labels);
  void add(const MaskQuality& other);  // another frame's counts
  double precision() const;            // TP / (TP + FP); 0 when nothing was predicted dynamic
  double recall() const;               // TP / (TP + FN); 0 when nothing is dynamic
  double iou() const;                  // TP / (TP + FP + FN) of the dynamic class
};

}  // namespace glidr::mask
