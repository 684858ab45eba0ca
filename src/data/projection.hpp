#pragma once
// Spherical range-image projection (the KITTI convention of the GLiDR and DSLR code):
//   u = 0.5 * (1 - atan2(y, x) / pi) * W,   v = (1 - (pitch - fov_down) / fov) * H,
//   pitch = asin(z / r), fov = fov_up - fov_down,
// so row 0 is the top beam and column 0 looks backwards (-x), the image centre forwards (+x).
// The nearest point wins a pixel. Non-finite points, points at the origin and points outside the
// vertical field of view are dropped and counted, never projected silently.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/math.hpp"
#include "core/node_image.hpp"
#include "data/kitti.hpp"

namespace glidr::data {

// The projection's formulas, one home for every module (in the caller's precision, T float or
// double). project() below runs the same formulas in a vectorised loop of its own.

/// A point's azimuth, radians in (-pi, pi]: 0 straight ahead (+x), positive to the left (+y).
template <class T>
T azimuth(T x, T y) {
  return std::atan2(y, x);
}

/// A point's column as a fraction of the turn, in [0, 1]: 0.5 (1 - azimuth / pi); the image
/// column is this times the width.
template <class T>
T column_fraction(T x, T y) {
  return T(0.5) * (T(1) - azimuth(x, y) / T(kPi));
}

/// A point's row by elevation as a fraction of the field of view from its top edge, in [0, 1)
/// inside it: 1 - (asin(z / range) - fov_down) / fov, the angles in radians; range > 0.
template <class T>
T row_fraction_by_elevation(T z, T range, T fov_down, T fov) {
  return T(1) - (std::asin(z / range) - fov_down) / fov;
}

/// The row of laser `laser` of `beams` (rows from the point order) in an image `height` high:
/// floor((laser + 1/2) height / beams), so that a laser lands on its own row at any height.
inline double laser_row(int laser, int beams, int height) { return std::floor((laser + 0.5) * height / beams); }

/// A spinning LiDAR's vertical geometry and default image width.
struct SensorProfile {
  std::string name;
  int beams = 64;               // image height H
  double fov_up_deg = 3.0;      // elevation of the top edge of row 0
  double fov_down_deg = -25.0;  // elevation of the bottom edge of row H-1
  int columns = 1024;           // image width W
  /// Rows from the points' stored order, not their elevation (scan unfolding: Triess et al.,
  /// "Scan-based Semantic Segmentation of LiDAR Point Clouds: An Experimental Study", IV 2020),
  /// for raw scans that store their lasers one after another, top first, each sweeping one turn
  /// (KITTI's .bin): row b is laser b (data/scan_order.hpp). On real HDL-64E scans a laser's
  /// points spread over about a degree of elevation, and the elevation projection leaves 19-23 %
  /// of the 16 x 128 image empty, against 9-11 % by laser (experiments/scan_order); our
  /// simulator's beams keep their elevations.
  bool rows_from_scan_order = false;
};

/// "hdl64": KITTI's Velodyne HDL-64E, 64 beams, +3 to -25 deg, 1024 columns.
/// "vlp16": Velodyne VLP-16, 16 beams, +15 to -15 deg, 1024 columns.
/// "hdl64-rings": KITTI's HDL-64E with rows_from_scan_order (the fields of view are then unused).
/// "sim-hdl64": our simulator's HDL-64E (beams from +2 to -24.9 deg, sim/lidar.hpp), with the
/// image edges half a beam spacing beyond the outer beams, so that beam b lands in row b.
/// Throws Error for any other name.
SensorProfile sensor_profile(const std::string& name);

/// A range image: channels stored row-major [H * W], pixel p = row * W + col.
struct RangeImage {
  int height = 0;
  int width = 0;
  std::vector<float> x, y, z;             // metres, LiDAR frame; 0 where no return
  std::vector<float> range;               // metres; 0 where no return
  std::vector<float> intensity;           // reflectance; 0 where no return
  std::vector<std::int32_t> point_index;  // index of the winning input point; -1: no return
  std::vector<std::uint32_t> label;       // SemanticKITTI label of the winner; 0 when unknown

  RangeImage() = default;
  RangeImage(int height, int width);
  int pixels() const { return height * width; }
  bool has_return(int pixel) const { return point_index[pixel] >= 0; }
  int returns() const;
};

struct ProjectionStats {
  std::size_t points = 0;       // input points
  std::size_t nonfinite = 0;    // NaN or Inf coordinates: dropped
  std::size_t zero_range = 0;   // at the sensor origin: dropped
  std::size_t outside_fov = 0;  // above fov_up or below fov_down: dropped
  std::size_t occluded = 0;     // lost a pixel to a nearer point
  std::size_t pixels_filled = 0;
};

struct Projection {
  RangeImage image;
  ProjectionStats stats;
  /// Each input point's laser (scan_order_rows) when the sensor's rows come from the point order;
  /// empty otherwise. Found once here, for whoever places the raw points in the image again.
  std::vector<std::int32_t> lasers;
};

/// Projects `scan` onto an H x W image of `sensor`'s field of view (H = sensor.beams and
/// W = sensor.columns unless given). `labels`, when not null, must have one label per point.
Projection project(const Scan& scan, const std::vector<std::uint32_t>* labels, const SensorProfile& sensor,
                   int height = 0, int width = 0);

/// The paper's sparse setting: every 4th beam and every 8th column (64 x 1024 -> 16 x 128).
constexpr int kSparseBeamStride = 4, kSparseColStride = 8;
/// The largest image project() makes: a side, and pixels in all (about 450 MB of RangeImage).
constexpr int kMaxImageSide = 1 << 16;
constexpr std::int64_t kMaxImagePixels = 1 << 24;
/// Throws Error unless a height x width image is within those bounds.
void check_image_size(int height, int width);

/// Keeps every `beam_stride`-th row and every `col_stride`-th column, starting at row 0 and
/// column 0 (the paper's sparsification with kSparseBeamStride and kSparseColStride).
RangeImage sparsify(const RangeImage& image, int beam_stride, int col_stride);

/// Everything that turns a raw scan into the network's input image: sensor, image size, strides.
struct ImageOptions {
  SensorProfile sensor = sensor_profile("hdl64");
  int height = 0;       // 0: sensor.beams
  int width = 0;        // 0: sensor.columns
  int beam_stride = 1;  // the paper's sparse setting: kSparseBeamStride
  int col_stride = 1;   // the paper's sparse setting: kSparseColStride

  /// The paper's sparse input (16 x 128) of `sensor`'s full image.
  static ImageOptions sparse(const std::string& sensor = "hdl64");
  /// The same image with its rows by elevation over the sensor's field of view: for a frame of a
  /// run whose lasers its point order does not give (a partial scan: ScanOrderError).
  ImageOptions by_elevation() const;
};

/// project() then sparsify(): the preprocessing of one scan (benchmarked as preprocess_ms).
Projection project_image(const Scan& scan, const std::vector<std::uint32_t>* labels, const ImageOptions& options);

/// The points of the pixels that have a return, row-major, with their labels when wanted.
Scan back_project(const RangeImage& image, std::vector<std::uint32_t>* labels = nullptr);

/// [3, H, W] float32 x, y, z (the authors' layout); zeros where there is no return.
std::vector<float> to_xyz_chw(const RangeImage& image);

/// The image's pixels as the network's nodes.
NodeImage to_node_image(const RangeImage& image);

/// A scan as the network's sparse input sees it: the points of the pixels of `options`' image
/// that have a return (the scan itself when no stride is above 1), with their labels when given.
Scan sparse_scan(const Scan& scan, const ImageOptions& options, const std::vector<std::uint32_t>* labels = nullptr,
                 std::vector<std::uint32_t>* sparse_labels = nullptr);

/// sparse_scan; where `options`' rows come from the point order and the scan's lasers are not
/// found there (ScanOrderError: a partial scan), sparse_scan by elevation (by_elevation()), with
/// the refusal in `why`; `why` is cleared otherwise.
Scan sparse_scan_or_by_elevation(const Scan& scan, const ImageOptions& options, std::string& why);

/// A range image from a [3, H, W] xyz array. A pixel whose x, y, z are all 0 has no return;
/// otherwise point_index is the pixel index. Non-finite pixels are treated as no return.
RangeImage from_xyz_chw(const float* xyz, int height, int width);

/// Converts the authors' CARLA-64 / ARD-16 polar layout [2, H, W] = (horizontal range, z) to
/// [3, H, W] xyz with azimuth_j = 2 pi j / (W - 1) (numpy linspace(0, 2 pi, W)).
std::vector<float> polar_to_xyz_chw(const float* polar, int height, int width);

}  // namespace glidr::data
