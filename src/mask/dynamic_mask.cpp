#include "mask/dynamic_mask.hpp"

#include <cmath>

#include "data/error.hpp"

namespace glidr::mask {

DynamicMask dynamic_mask(const data::Scan& scan, const StaticImage& output, const data::ImageOptions& image,
                         const MaskOptions& options) {
  const int full_height = image.height > 0 ? image.height : image.sensor.beams;
  const int full_width = image.width > 0 ? image.width : image.sensor.columns;
  if (full_height / image.beam_stride != output.height || full_width / image.col_stride != output.width) {
    throw Error("mask: the output image " + std::to_string(output.height) + " x " + std::to_string(output.width) +
                " is not the sparsified " + std::to_string(full_height) + " x " + std::to_string(full_width));
  }
  constexpr double kPi = 3.14159265358979323846;
  const double fov_down = image.sensor.fov_down_deg * kPi / 180.0;
  const double fov = (image.sensor.fov_up_deg - image.sensor.fov_down_deg) * kPi / 180.0;
  std::vector<float> output_range(std::size_t(output.height) * output.width, 0.f);
  for (std::size_t p = 0; p < output_range.size(); ++p) {
    const float* q = output.xyz + 3 * p;
    if (output.valid[p]) output_range[p] = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  }

  DynamicMask mask;
  mask.labels.assign(scan.size(), kUnlabelled);
  const auto ground = ground_points(scan, options.ground);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const auto& p = scan[i];
    const double range = std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z);
    if (!std::isfinite(range) || range <= 0) {
      ++mask.unlabelled;
      continue;
    }
    // Continuous coordinates in the sparse image (pixel centres at integers).
    const double u = 0.5 * (1.0 - std::atan2(double(p.y), double(p.x)) / kPi) * full_width / image.col_stride;
    const double v = (1.0 - (std::asin(double(p.z) / range) - fov_down) / fov) * full_height / image.beam_stride;
    if (v < 0 || v >= double(full_height) / image.beam_stride) {
      ++mask.unlabelled;
      continue;
    }
    if (ground[i]) {
      mask.labels[i] = kStaticLabel;
      ++mask.ground;
      continue;
    }
    const int c0 = int(std::floor(u)), r0 = int(std::floor(v));
    bool compared = false, explained = false;
    for (int dr = 0; dr <= 1; ++dr) {
      const int r = std::min(r0 + dr, output.height - 1);
      for (int dc = 0; dc <= 1; ++dc) {
        const int c = ((c0 + dc) % output.width + output.width) % output.width;
        const std::size_t pixel = std::size_t(r) * output.width + c;
        if (!output.valid[pixel]) continue;
        compared = true;
        explained = explained || std::abs(range - double(output_range[pixel])) <= options.tau;
      }
    }
    if (!compared) {
      ++mask.unlabelled;
    } else if (explained) {
      mask.labels[i] = kStaticLabel;
    } else {
      mask.labels[i] = kDynamicLabel;
      ++mask.dynamic;
    }
  }
  return mask;
}

}  // namespace glidr::mask
