#include "mask/dynamic_mask.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/math.hpp"
#include "data/scan_order.hpp"

namespace glidr::mask {

bool input_support_from_name(const std::string& name) {
  if (name == "input") return true;
  if (name == "none") return false;
  throw Error("mask support: '" + name + "' is not one of input, none");
}

std::string input_support_name(bool input_support) { return input_support ? "input" : "none"; }

PixelCoordinates sparse_coordinates(const Scan& scan, const data::ImageOptions& image,
                                    const std::vector<std::int32_t>* lasers) {
  const int full_height = image.height > 0 ? image.height : image.sensor.beams;
  const int full_width = image.width > 0 ? image.width : image.sensor.columns;
  const double fov_down = image.sensor.fov_down_deg * kPi / 180.0;
  const double fov = (image.sensor.fov_up_deg - image.sensor.fov_down_deg) * kPi / 180.0;
  const double rows = double(full_height / image.beam_stride);
  std::vector<std::int32_t> found;
  if (image.sensor.rows_from_scan_order && !lasers) found = data::scan_order_rows(scan, image.sensor.beams);
  const std::vector<std::int32_t>& laser = lasers ? *lasers : found;
  if (image.sensor.rows_from_scan_order && laser.size() != scan.size()) {
    throw Error("mask: " + std::to_string(laser.size()) + " lasers for " + std::to_string(scan.size()) + " points");
  }
  PixelCoordinates c;
  c.u.assign(scan.size(), std::numeric_limits<float>::quiet_NaN());
  c.v = c.u;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const auto& p = scan[i];
    const double range = std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z);
    if (!std::isfinite(range) || range <= 0) continue;
    // The projection of data/projection.hpp, divided by the strides: by elevation, or by laser at
    // its row's index (laser b in row floor((b + 1/2) H / beams)), so that the nearest row of a
    // sampled laser is its own at any stride.
    const double full_v = !image.sensor.rows_from_scan_order
                              ? data::row_fraction_by_elevation(double(p.z), range, fov_down, fov) * full_height
                              : data::laser_row(laser[i], image.sensor.beams, full_height);
    const double v = full_v / image.beam_stride;
    if (v < 0 || v >= rows) continue;
    c.u[i] = float(data::column_fraction(double(p.x), double(p.y)) * full_width / image.col_stride);
    c.v[i] = float(v);
  }
  return c;
}

DynamicMask dynamic_mask(const Scan& scan, const PixelCoordinates& coordinates, const StaticScan& output,
                         const MaskOptions& options) {
  if (coordinates.u.size() != scan.size() || coordinates.v.size() != scan.size()) {
    throw Error("mask: " + std::to_string(coordinates.u.size()) + " pixel coordinates for " +
                std::to_string(scan.size()) + " points");
  }
  const NodeImageView& image = output.image;
  const NodeImageView& input = output.input;
  if (input.xyz && (input.height != image.height || input.width != image.width)) {
    throw Error("mask: a " + std::to_string(input.height) + " x " + std::to_string(input.width) + " input for a " +
                std::to_string(image.height) + " x " + std::to_string(image.width) + " output");
  }
  const bool supported_only = options.input_support && input.xyz;
  std::vector<float> output_range(std::size_t(image.nodes()), 0.f);
  std::vector<std::uint8_t> input_dynamic(supported_only ? output_range.size() : 0, 0);
  for (std::size_t p = 0; p < output_range.size(); ++p) {
    const float* q = image.xyz + 3 * p;
    if (image.valid[p]) output_range[p] = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    if (!supported_only || !input.valid[p]) continue;
    // In the arithmetic of the test below, so that an input node is its own support exactly.
    const float* in = input.xyz + 3 * p;
    const double range = std::sqrt(double(in[0]) * in[0] + double(in[1]) * in[1] + double(in[2]) * in[2]);
    input_dynamic[p] =
        (output.empty && output.empty[p]) || (image.valid[p] && range < double(output_range[p]) - options.tau);
  }
  const auto pixel_at = [&](int row, int c) {  // the column wraps round
    return std::size_t(row) * image.width + std::size_t(((c % image.width) + image.width) % image.width);
  };
  DynamicMask mask;
  mask.labels.assign(scan.size(), kUnlabelled);
  const auto ground = ground_points(scan, options.ground);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const float u = coordinates.u[i], v = coordinates.v[i];
    if (!std::isfinite(u) || !std::isfinite(v)) {
      ++mask.unlabelled;
      continue;
    }
    if (ground[i]) {
      mask.labels[i] = kStaticLabel;
      ++mask.ground;
      continue;
    }
    const auto& p = scan[i];
    const double range = std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z);
    // The two output pixels that bracket the point in azimuth on the nearest row (same elevation,
    // so comparable ranges); if neither holds a point, those of the other bracketing row.
    const int c0 = int(std::floor(u)), nearest_row = int(std::lround(v));
    const int other_row = nearest_row == int(std::floor(v)) ? nearest_row + 1 : nearest_row - 1;
    double nearest_static = std::numeric_limits<double>::infinity();
    bool sampled = false, supported = !supported_only;
    // A point on a sampled column (a pixel's own point, or a raw point of that column) has one.
    const int last = u - float(c0) < 1e-3f ? c0 : c0 + 1;
    for (int row : {nearest_row, other_row}) {
      if (row < 0 || row >= image.height) continue;
      for (int c = c0; c <= last; ++c) {
        const std::size_t pixel = pixel_at(row, c);
        if (image.valid[pixel]) nearest_static = std::min(nearest_static, double(output_range[pixel]));
        sampled = sampled || image.valid[pixel] || (output.empty && output.empty[pixel]);
      }
      if (sampled) break;
    }
    // The support is sought on both rows around the point: a raw point near an object's top or
    // bottom edge has its nearest row above or below the object.
    for (int row : {nearest_row, other_row})
      for (int c = c0; c <= last && !supported; ++c)
        if (row >= 0 && row < image.height) supported = input_dynamic[pixel_at(row, c)];
    if (!sampled) {
      ++mask.unlabelled;
    } else if (supported && range < nearest_static - options.tau) {
      mask.labels[i] = kDynamicLabel;
      ++mask.dynamic;
    } else {
      mask.labels[i] = kStaticLabel;
    }
  }
  if (options.objects.rule == ObjectRule::Shape) {  // the network aside: the shape guard decides
    for (std::size_t i = 0; i < scan.size(); ++i)
      if (!ground[i] && mask.labels[i] == kStaticLabel) mask.labels[i] = kDynamicLabel;
  }
  if (options.objects.rule != ObjectRule::None) {
    vote_objects(scan, mask.labels, ground, options.objects);
    mask.dynamic = std::size_t(std::count(mask.labels.begin(), mask.labels.end(), kDynamicLabel));
  }
  return mask;
}

}  // namespace glidr::mask
