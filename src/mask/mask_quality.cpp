#include "mask/mask_quality.hpp"

#include "core/error.hpp"
#include "data/kitti.hpp"
#include "data/semantic_kitti.hpp"
#include "mask/dynamic_mask.hpp"

namespace glidr::mask {

void MaskQuality::add(const std::vector<std::uint32_t>& mask_labels,
                      const std::vector<std::uint32_t>& semantic_labels) {
  if (mask_labels.size() != semantic_labels.size()) {
    throw Error("mask quality: " + std::to_string(mask_labels.size()) + " mask labels for " +
                std::to_string(semantic_labels.size()) + " ground-truth labels");
  }
  for (std::size_t i = 0; i < mask_labels.size(); ++i) {
    const bool predicted = mask_labels[i] == kDynamicLabel;
    const bool truth = data::is_movable(data::semantic_id(semantic_labels[i]));
    true_positive += predicted && truth;
    false_positive += predicted && !truth;
    false_negative += !predicted && truth;
  }
  points += std::int64_t(mask_labels.size());
}

void MaskQuality::add(const MaskQuality& other) {
  true_positive += other.true_positive;
  false_positive += other.false_positive;
  false_negative += other.false_negative;
  points += other.points;
}

namespace {
double ratio(std::int64_t a, std::int64_t b) { return b > 0 ? double(a) / double(b) : 0.0; }
}  // namespace

double MaskQuality::precision() const { return ratio(true_positive, true_positive + false_positive); }
double MaskQuality::recall() const { return ratio(true_positive, true_positive + false_negative); }
double MaskQuality::iou() const { return ratio(true_positive, true_positive + false_positive + false_negative); }

}  // namespace glidr::mask
