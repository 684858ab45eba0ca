#pragma once
// The static/dynamic mask (paper, Sec. 4: "subtract the dynamic input from the augmented
// output"): ground points are removed first (ground.hpp); every other input point is compared
// with the augmented static scan along its own ray. Its pixel in the network's (sparse) range
// image has up to four valid neighbouring output pixels (the bilinear neighbours, azimuth wrapping
// round); the point is static when its range is within `tau` of the range of any of them, and
// dynamic when it is farther than `tau` from all of them (in front of the static surface, as a
// car is, or behind it). A point with no valid output pixel around it, or one the projection
// drops (non-finite, at the origin, outside the field of view), is left unlabelled.
//
// Encoding of the written .label files: the LiDAR-MOS convention of SemanticKITTI, so existing
// viewers show it: 9 static, 251 moving (dynamic), 0 unlabelled.
#include <cstdint>
#include <vector>

#include "data/kitti.hpp"
#include "data/projection.hpp"
#include "mask/ground.hpp"

namespace glidr::mask {

constexpr std::uint32_t kStaticLabel = 9, kDynamicLabel = 251, kUnlabelled = 0;

struct MaskOptions {
  float tau = 1.0f;  // metres along the ray
  GroundOptions ground;
};

/// The augmented static scan as the network's image: node-major [height * width, 3] metres, and
/// which pixels hold a point (returns of the network's input).
struct StaticImage {
  const float* xyz = nullptr;
  const std::uint8_t* valid = nullptr;
  int height = 0, width = 0;
};

struct DynamicMask {
  std::vector<std::uint32_t> labels;  // one per input point: kStaticLabel, kDynamicLabel or kUnlabelled
  std::size_t ground = 0, dynamic = 0, unlabelled = 0;
};

/// `image` is how the raw scan was turned into the network's input (sensor, size, strides):
/// output pixel (r, c) is full-image pixel (r * beam_stride, c * col_stride).
DynamicMask dynamic_mask(const data::Scan& scan, const StaticImage& output, const data::ImageOptions& image,
                         const MaskOptions& options = {});

}  // namespace glidr::mask
