#include "data/projection.hpp"

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/math.hpp"
#include "data/fast_atan2.hpp"
#include "data/scan_order.hpp"

namespace glidr::data {

SensorProfile sensor_profile(const std::string& name) {
  if (name == "hdl64") return {"hdl64", 64, 3.0, -25.0, 1024};
  if (name == "hdl64-rings") return {"hdl64-rings", 64, 3.0, -25.0, 1024, true};
  if (name == "vlp16") return {"vlp16", 16, 15.0, -15.0, 1024};
  if (name == "sim-hdl64") {
    const double half_spacing = 0.5 * (2.0 + 24.9) / 63.0;
    return {"sim-hdl64", 64, 2.0 + half_spacing, -24.9 - half_spacing, 1024};
  }
  throw Error("unknown sensor '" + name + "' (known: hdl64, hdl64-rings, vlp16, sim-hdl64)");
}

RangeImage::RangeImage(int h, int w)
    : height(h),
      width(w),
      x(std::size_t(h) * w, 0.f),
      y(std::size_t(h) * w, 0.f),
      z(std::size_t(h) * w, 0.f),
      range(std::size_t(h) * w, 0.f),
      intensity(std::size_t(h) * w, 0.f),
      point_index(std::size_t(h) * w, -1),
      label(std::size_t(h) * w, 0u) {}

int RangeImage::returns() const {
  int count = 0;
  for (auto index : point_index) count += index >= 0;
  return count;
}

void check_image_size(int height, int width) {
  if (height > kMaxImageSide || width > kMaxImageSide || std::int64_t(height) * width > kMaxImagePixels) {
    throw Error("a " + std::to_string(height) + " x " + std::to_string(width) + " image is more than " +
                std::to_string(kMaxImageSide) + " a side or " + std::to_string(kMaxImagePixels) + " pixels");
  }
}

Projection project(const Scan& scan, const std::vector<std::uint32_t>* labels, const SensorProfile& sensor, int height,
                   int width) {
  if (height <= 0) height = sensor.beams;
  if (width <= 0) width = sensor.columns;
  check_image_size(height, width);
  if (sensor.fov_up_deg <= sensor.fov_down_deg) {
    throw Error("sensor '" + sensor.name + "': fov_up must be above fov_down");
  }
  if (labels && labels->size() != scan.size()) {
    throw Error("label count " + std::to_string(labels->size()) + " does not match the scan's " +
                std::to_string(scan.size()) + " points");
  }
  const double fov_down = sensor.fov_down_deg * kPi / 180.0;
  const double fov = (sensor.fov_up_deg - sensor.fov_down_deg) * kPi / 180.0;

  Projection result{RangeImage(height, width), {}, {}};
  RangeImage& image = result.image;
  ProjectionStats& stats = result.stats;
  stats.points = scan.size();
  std::fill(image.range.begin(), image.range.end(), std::numeric_limits<float>::infinity());

  // Pass 1 (vectorisable, no branches): the pixel and range of every point, -1 for dropped points
  // with the reason kept in `drop`. u = (0.5 - yaw / 2 pi) W, v = (1 - (pitch - fov_down) / fov) H.
  const float u_scale = float(0.5 / kPi) * float(width);
  const float v_scale = float(1.0 / fov) * float(height);
  const float v_offset = float(1.0 + fov_down / fov) * float(height);
  const std::size_t n = scan.size();
  // Rows from the point order: laser b's centre in the elevation formula's units, v = b + 1/2.
  std::vector<float> laser_v;
  if (sensor.rows_from_scan_order) {
    result.lasers = scan_order_rows(scan, sensor.beams);
    laser_v.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      laser_v[i] = (float(result.lasers[i]) + 0.5f) * float(height) / float(sensor.beams);
  }
  const float* by_order = laser_v.empty() ? nullptr : laser_v.data();
  std::vector<std::int32_t> pixel_of(n);  // >= 0: the pixel; kNonFinite, kZeroRange, kOutsideFov
  std::vector<float> range_of(n);
  constexpr std::int32_t kNonFinite = -1, kZeroRange = -2, kOutsideFov = -3;
  const PointXYZI* points = scan.data();
  std::int32_t* pixels_out = pixel_of.data();
  float* ranges_out = range_of.data();
  for (std::size_t i = 0; i < n; ++i) {
    const float px = points[i].x, py = points[i].y, pz = points[i].z;
    // The sum is NaN or Inf when a coordinate is (or when they are absurdly large, ~1e38 m);
    // unlike std::isfinite, one compare vectorises.
    const bool finite = std::fabs(px) + std::fabs(py) + std::fabs(pz) <= std::numeric_limits<float>::max();
    const float x = finite ? px : 1.f, y = finite ? py : 0.f, z = finite ? pz : 0.f;
    const float horizontal = std::sqrt(x * x + y * y);
    const float r = std::sqrt(horizontal * horizontal + z * z);
    const float v = by_order ? by_order[i] : v_offset - fast_atan2(z, horizontal) * v_scale;
    const float u = 0.5f * float(width) - fast_atan2(y, x) * u_scale;
    const bool inside = (v >= 0.f) & (v < float(height));
    int col = int(u), row = int(v);
    col = col < 0 ? 0 : col > width - 1 ? width - 1 : col;
    row = row < 0 ? 0 : row > height - 1 ? height - 1 : row;
    const std::int32_t pixel = row * width + col;
    std::int32_t code = inside ? pixel : kOutsideFov;
    code = r > 0.f ? code : kZeroRange;
    code = finite ? code : kNonFinite;
    pixels_out[i] = code;
    ranges_out[i] = r;
  }
  // Pass 2: the nearest point wins each pixel (ties: the first).
  std::size_t nonfinite = 0, zero_range = 0, outside_fov = 0, occluded = 0;
  float* best_range = image.range.data();
  std::int32_t* winner = image.point_index.data();
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t pixel = pixels_out[i];
    if (pixel < 0) {
      nonfinite += pixel == kNonFinite;
      zero_range += pixel == kZeroRange;
      outside_fov += pixel == kOutsideFov;
      continue;
    }
    if (ranges_out[i] < best_range[pixel]) {
      occluded += winner[pixel] >= 0;
      best_range[pixel] = ranges_out[i];
      winner[pixel] = std::int32_t(i);
    } else {
      ++occluded;
    }
  }
  stats.nonfinite = nonfinite;
  stats.zero_range = zero_range;
  stats.outside_fov = outside_fov;
  stats.occluded = occluded;
  for (int pixel = 0; pixel < image.pixels(); ++pixel) {
    const std::int32_t i = image.point_index[pixel];
    if (i < 0) {
      image.range[pixel] = 0.f;
      continue;
    }
    ++stats.pixels_filled;
    const PointXYZI& p = scan[std::size_t(i)];
    image.x[pixel] = p.x;
    image.y[pixel] = p.y;
    image.z[pixel] = p.z;
    image.intensity[pixel] = p.intensity;
    if (labels) image.label[pixel] = (*labels)[std::size_t(i)];
  }
  return result;
}

RangeImage sparsify(const RangeImage& image, int beam_stride, int col_stride) {
  if (col_stride <= 0 || beam_stride <= 0) throw Error("sparsify: strides must be positive");
  // Rounded up, without the overflow of (height + stride - 1) at a stride near INT_MAX.
  const int height = image.height > 0 ? 1 + (image.height - 1) / beam_stride : 0;
  const int width = image.width > 0 ? 1 + (image.width - 1) / col_stride : 0;
  RangeImage sparse(height, width);
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const int from = row * beam_stride * image.width + col * col_stride;
      const int to = row * width + col;
      sparse.x[to] = image.x[from];
      sparse.y[to] = image.y[from];
      sparse.z[to] = image.z[from];
      sparse.range[to] = image.range[from];
      sparse.intensity[to] = image.intensity[from];
      sparse.point_index[to] = image.point_index[from];
      sparse.label[to] = image.label[from];
    }
  }
  return sparse;
}

Projection project_image(const Scan& scan, const std::vector<std::uint32_t>* labels, const ImageOptions& options) {
  Projection projection = project(scan, labels, options.sensor, options.height, options.width);
  if (options.col_stride != 1 || options.beam_stride != 1) {
    projection.image = sparsify(projection.image, options.beam_stride, options.col_stride);
  }
  return projection;
}

Scan back_project(const RangeImage& image, std::vector<std::uint32_t>* labels) {
  Scan points;
  points.reserve(std::size_t(image.returns()));
  if (labels) labels->clear();
  for (int pixel = 0; pixel < image.pixels(); ++pixel) {
    if (!image.has_return(pixel)) continue;
    points.push_back({image.x[pixel], image.y[pixel], image.z[pixel], image.intensity[pixel]});
    if (labels) labels->push_back(image.label[pixel]);
  }
  return points;
}

std::vector<float> to_xyz_chw(const RangeImage& image) {
  const std::size_t n = std::size_t(image.pixels());
  std::vector<float> xyz(3 * n);
  std::copy(image.x.begin(), image.x.end(), xyz.begin());
  std::copy(image.y.begin(), image.y.end(), xyz.begin() + std::ptrdiff_t(n));
  std::copy(image.z.begin(), image.z.end(), xyz.begin() + std::ptrdiff_t(2 * n));
  return xyz;
}

RangeImage from_xyz_chw(const float* xyz, int height, int width) {
  RangeImage image(height, width);
  const std::size_t n = std::size_t(height) * width;
  for (std::size_t pixel = 0; pixel < n; ++pixel) {
    const float x = xyz[pixel], y = xyz[n + pixel], z = xyz[2 * n + pixel];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
    if (x == 0.f && y == 0.f && z == 0.f) continue;
    image.x[pixel] = x;
    image.y[pixel] = y;
    image.z[pixel] = z;
    image.range[pixel] = std::sqrt(x * x + y * y + z * z);
    image.point_index[pixel] = std::int32_t(pixel);
  }
  return image;
}

std::vector<float> polar_to_xyz_chw(const float* polar, int height, int width) {
  constexpr double kTwoPi = 6.28318530717958647692;
  const std::size_t n = std::size_t(height) * width;
  std::vector<float> xyz(3 * n);
  for (int col = 0; col < width; ++col) {
    const double azimuth = width > 1 ? kTwoPi * col / (width - 1) : 0.0;
    const float c = float(std::cos(azimuth)), s = float(std::sin(azimuth));
    for (int row = 0; row < height; ++row) {
      const std::size_t pixel = std::size_t(row) * width + col;
      const float horizontal = polar[pixel];
      xyz[pixel] = horizontal * c;
      xyz[n + pixel] = horizontal * s;
      xyz[2 * n + pixel] = polar[n + pixel];
    }
  }
  return xyz;
}

ImageOptions ImageOptions::sparse(const std::string& sensor) {
  ImageOptions o;
  o.sensor = sensor_profile(sensor);
  o.beam_stride = kSparseBeamStride;
  o.col_stride = kSparseColStride;
  return o;
}

Scan sparse_scan_or_by_elevation(const Scan& scan, const ImageOptions& options, std::string& why) {
  why.clear();
  try {
    return sparse_scan(scan, options);
  } catch (const ScanOrderError& e) {
    why = e.what();
    return sparse_scan(scan, options.by_elevation());
  }
}

ImageOptions ImageOptions::by_elevation() const {
  ImageOptions o = *this;
  if (o.sensor.rows_from_scan_order) o.sensor = sensor_profile("hdl64");
  o.sensor.beams = sensor.beams;
  o.sensor.columns = sensor.columns;
  return o;
}

NodeImage to_node_image(const RangeImage& image) {
  NodeImage nodes(image.height, image.width);
  for (int p = 0; p < image.pixels(); ++p) {
    if (!image.has_return(p)) continue;
    nodes.xyz[3 * std::size_t(p)] = image.x[std::size_t(p)];
    nodes.xyz[3 * std::size_t(p) + 1] = image.y[std::size_t(p)];
    nodes.xyz[3 * std::size_t(p) + 2] = image.z[std::size_t(p)];
    nodes.valid[std::size_t(p)] = 1;
  }
  return nodes;
}

Scan sparse_scan(const Scan& scan, const ImageOptions& options, const std::vector<std::uint32_t>* labels,
                 std::vector<std::uint32_t>* sparse_labels) {
  if (options.beam_stride <= 1 && options.col_stride <= 1) {
    if (sparse_labels && labels) *sparse_labels = *labels;
    return scan;
  }
  return back_project(project_image(scan, labels, options).image, sparse_labels);
}

}  // namespace glidr::data
