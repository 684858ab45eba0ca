// Spherical projection against a double-precision reference of REFERENCE.md's formula.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "data/kitti.hpp"
#include "data/projection.hpp"
#include "data/scan_order.hpp"
#include "test_util.hpp"

namespace glidr::data {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// The reference pixel of a point: u = 0.5 (1 - atan2(y, x) / pi) W, v = (1 - (pitch - down) / fov) H.
struct RefPixel {
  bool inside;
  int row, col;
};
RefPixel reference_pixel(const PointXYZI& p, const SensorProfile& s, int h, int w) {
  const double r = std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z);
  const double pitch = std::asin(p.z / r);
  const double down = s.fov_down_deg * kPi / 180, fov = (s.fov_up_deg - s.fov_down_deg) * kPi / 180;
  const double u = 0.5 * (1 - std::atan2(p.y, p.x) / kPi) * w;
  const double v = (1 - (pitch - down) / fov) * h;
  return {v >= 0 && v < h, std::min(h - 1, int(std::floor(v))), std::min(w - 1, std::max(0, int(std::floor(u))))};
}

/// A point at the centre of pixel (row, col) at range r.
PointXYZI point_at(const SensorProfile& s, int h, int w, int row, int col, double r) {
  const double down = s.fov_down_deg * kPi / 180, fov = (s.fov_up_deg - s.fov_down_deg) * kPi / 180;
  const double pitch = down + (1 - (row + 0.5) / h) * fov;
  const double yaw = (1 - 2 * (col + 0.5) / w) * kPi;
  return {float(r * std::cos(pitch) * std::cos(yaw)), float(r * std::cos(pitch) * std::sin(yaw)),
          float(r * std::sin(pitch)), 0.25f};
}

TEST(ProjectionFormulas, HandComputedColumnsRowsAndLasers) {
  // Column: straight ahead is the image's centre, left (+y) a quarter in, behind the edges.
  EXPECT_DOUBLE_EQ(column_fraction(1.0, 0.0), 0.5);
  EXPECT_DOUBLE_EQ(column_fraction(0.0, 1.0), 0.25);
  EXPECT_DOUBLE_EQ(column_fraction(0.0, -1.0), 0.75);
  EXPECT_NEAR(column_fraction(-1.0, 1e-9), 0.0, 1e-9);
  EXPECT_NEAR(column_fraction(-1.0, -1e-9), 1.0, 1e-9);
  EXPECT_FLOAT_EQ(column_fraction(1.f, 0.f), 0.5f);
  EXPECT_DOUBLE_EQ(azimuth(0.0, 2.0), kPi / 2);
  // Row by elevation: the field of view's top edge is 0, its bottom edge 1, linear in the angle.
  const double up = 3.0 * kPi / 180, down = -25.0 * kPi / 180, fov = up - down;
  EXPECT_NEAR(row_fraction_by_elevation(std::sin(up), 1.0, down, fov), 0.0, 1e-12);
  EXPECT_NEAR(row_fraction_by_elevation(2 * std::sin(down), 2.0, down, fov), 1.0, 1e-12);
  EXPECT_NEAR(row_fraction_by_elevation(0.0, 5.0, down, fov), 3.0 / 28.0, 1e-12);
  // Laser rows: 64 lasers on 16 rows, four to a row, the first and last at the image's edges.
  EXPECT_EQ(laser_row(0, 64, 16), 0);
  EXPECT_EQ(laser_row(3, 64, 16), 0);
  EXPECT_EQ(laser_row(4, 64, 16), 1);
  EXPECT_EQ(laser_row(63, 64, 16), 15);
  EXPECT_EQ(laser_row(63, 64, 64), 63);
}

TEST(Projection, PixelCentresLandInTheirPixel) {
  const auto sensor = sensor_profile("hdl64");
  Scan scan;
  for (int row = 0; row < 64; row += 7)
    for (int col = 0; col < 1024; col += 37) scan.push_back(point_at(sensor, 64, 1024, row, col, 5.0 + row));
  const auto result = project(scan, nullptr, sensor);
  ASSERT_EQ(result.stats.pixels_filled, scan.size());
  std::size_t i = 0;
  for (int row = 0; row < 64; row += 7)
    for (int col = 0; col < 1024; col += 37, ++i) {
      const int pixel = row * 1024 + col;
      ASSERT_EQ(result.image.point_index[std::size_t(pixel)], int(i)) << row << "," << col;
      EXPECT_NEAR(result.image.range[std::size_t(pixel)], 5.0 + row, 1e-4);
    }
  // Forward (+x) is the image centre, backward the edges, left (+y) the first half.
  const auto forward = project({{10, 0, 0, 0}}, nullptr, sensor).image;
  const auto index = std::find(forward.point_index.begin(), forward.point_index.end(), 0) - forward.point_index.begin();
  EXPECT_EQ(index % 1024, 512);
}

TEST(Projection, NearestPointWinsAndDroppedPointsAreCounted) {
  const auto sensor = sensor_profile("hdl64");
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const Scan scan = {{20, 0, 0, 0.1f}, {10, 0, 0, 0.2f}, {30, 0, 0, 0.3f}, {nan, 0, 0, 0},
                     {1, inf, 0, 0},   {0, 0, 0, 0},     {1, 0, 5, 0},     {1, 0, -5, 0}};
  const std::vector<std::uint32_t> labels = {10, 40, 50, 0, 0, 0, 0, 0};
  const auto result = project(scan, &labels, sensor);
  EXPECT_EQ(result.stats.points, 8u);
  EXPECT_EQ(result.stats.nonfinite, 2u);
  EXPECT_EQ(result.stats.zero_range, 1u);
  EXPECT_EQ(result.stats.outside_fov, 2u);
  EXPECT_EQ(result.stats.occluded, 2u);
  ASSERT_EQ(result.image.returns(), 1);
  const auto winner = back_project(result.image);
  EXPECT_EQ(winner[0].x, 10.f);
  EXPECT_EQ(winner[0].intensity, 0.2f);
  std::vector<std::uint32_t> winner_labels;
  back_project(result.image, &winner_labels);
  EXPECT_EQ(winner_labels, std::vector<std::uint32_t>{40});
  EXPECT_ERROR_MENTIONS(project(scan, &winner_labels, sensor), "label count 1", "8 points");
}

TEST(Projection, RealScanMatchesTheDoublePrecisionReference) {
  const auto scan = read_bin(test::kitti_sample() / "velodyne" / "000000.bin");
  const auto sensor = sensor_profile("hdl64");
  const auto result = project(scan, nullptr, sensor);
  std::size_t inside = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const auto ref = reference_pixel(scan[i], sensor, 64, 1024);
    inside += ref.inside;
  }
  // More than 95 % of the (all finite) points fall inside the 64 x 1024 image's field of view.
  EXPECT_GT(double(inside) / double(scan.size()), 0.95);
  EXPECT_EQ(result.stats.nonfinite, 0u);
  EXPECT_NEAR(double(result.stats.points - result.stats.outside_fov), double(inside), 5.0);
  // Every winning point lies in the pixel the reference formula gives it (the fast atan2 may
  // move a point across a pixel border only within float rounding), and back-projection returns
  // the winning point to within 1 cm.
  std::size_t winners = 0, same_pixel = 0;
  for (int pixel = 0; pixel < result.image.pixels(); ++pixel) {
    if (!result.image.has_return(pixel)) continue;
    ++winners;
    const auto& p = scan[std::size_t(result.image.point_index[std::size_t(pixel)])];
    const auto ref = reference_pixel(p, sensor, 64, 1024);
    same_pixel += ref.row * 1024 + ref.col == pixel;
    const float dx = result.image.x[std::size_t(pixel)] - p.x, dy = result.image.y[std::size_t(pixel)] - p.y,
                dz = result.image.z[std::size_t(pixel)] - p.z;
    EXPECT_LT(std::sqrt(dx * dx + dy * dy + dz * dz), 0.01f);
  }
  EXPECT_GT(winners, 40000u);
  EXPECT_GE(double(same_pixel) / double(winners), 0.999);
}

TEST(Projection, SparsifyKeepsEveryStrideThPixel) {
  const auto scan = read_bin(test::kitti_sample() / "velodyne" / "000001.bin");
  const auto full = project(scan, nullptr, sensor_profile("hdl64")).image;
  const auto sparse = sparsify(full, 4, 8);  // beams, then columns: H x W
  ASSERT_EQ(sparse.height, 16);
  ASSERT_EQ(sparse.width, 128);
  for (int row = 0; row < 16; ++row)
    for (int col = 0; col < 128; ++col) {
      const auto from = std::size_t(row * 4 * 1024 + col * 8), to = std::size_t(row * 128 + col);
      ASSERT_EQ(sparse.point_index[to], full.point_index[from]);
      ASSERT_EQ(sparse.range[to], full.range[from]);
    }
  ImageOptions options;
  options.col_stride = 8;
  options.beam_stride = 4;
  EXPECT_EQ(project_image(scan, nullptr, options).image.point_index, sparse.point_index);
  EXPECT_ERROR_MENTIONS(sparsify(full, 4, 0), "strides must be positive");
}

TEST(Projection, Vlp16ProfileAndCustomSizes) {
  const auto vlp = sensor_profile("vlp16");
  EXPECT_EQ(vlp.beams, 16);
  EXPECT_EQ(vlp.fov_up_deg, 15.0);
  const auto p = point_at(vlp, 16, 512, 3, 100, 12.0);
  const auto image = project({p}, nullptr, vlp, 16, 512).image;
  EXPECT_EQ(image.point_index[3 * 512 + 100], 0);
  EXPECT_ERROR_MENTIONS(sensor_profile("hdl32"), "unknown sensor 'hdl32'");
}

TEST(Projection, XyzArraysRoundTripThroughRangeImages) {
  const auto scan = read_bin(test::kitti_sample() / "velodyne" / "000002.bin");
  const auto image = project(scan, nullptr, sensor_profile("hdl64")).image;
  const auto xyz = to_xyz_chw(image);
  const auto back = from_xyz_chw(xyz.data(), image.height, image.width);
  EXPECT_EQ(back.returns(), image.returns());
  EXPECT_EQ(to_xyz_chw(back), xyz);
  for (int pixel = 0; pixel < image.pixels(); pixel += 97)
    EXPECT_NEAR(back.range[std::size_t(pixel)], image.range[std::size_t(pixel)], 1e-4);
}

/// A scan stored laser by laser as KITTI's: `beams` lasers from the top, each sweeping one turn
/// counter-clockwise from `start_deg` (the first laser) or just after it (the others' first points up
/// to 0.1 deg after), its elevation wandering by +-0.6 deg with the point (as a real HDL-64E's seen from the
/// sensor's origin), a fifth of the returns missing (never the scan's first). `laser` gets each point's laser.
Scan laser_by_laser(int beams, double start_deg, std::vector<std::int32_t>& laser, std::uint32_t seed = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  Scan scan;
  laser.clear();
  for (int b = 0; b < beams; ++b) {
    const double elevation = 2.0 - 26.0 * b / (beams - 1);  // degrees
    const double begin = start_deg + (b == 0 ? 0.0 : 0.1 * unit(rng));
    for (int k = 0; k < 2000; ++k) {
      if (unit(rng) < 0.2 && (b > 0 || k > 0)) continue;  // the scan's first point is the first laser's first
      const double azimuth = (begin + 360.0 * k / 2000) * kPi / 180,
                   pitch = (elevation + 1.2 * (unit(rng) - 0.5)) * kPi / 180;
      const double r = 3 + 60 * unit(rng);
      scan.push_back({float(r * std::cos(pitch) * std::cos(azimuth)), float(r * std::cos(pitch) * std::sin(azimuth)),
                      float(r * std::sin(pitch)), 0.f});
      laser.push_back(b);
    }
  }
  return scan;
}

TEST(ScanOrderRows, EachLaserOfAScanStoredLaserByLaserIsOneRow) {
  std::vector<std::int32_t> laser;
  for (const double start : {9.0, -179.95, 179.95}) {  // the cut anywhere, also where atan2 wraps
    const auto scan = laser_by_laser(64, start, laser);
    EXPECT_EQ(scan_order_rows(scan, 64), laser) << start;
  }
  const auto scan = laser_by_laser(64, 9.0, laser);
  const auto rings = project(scan, nullptr, sensor_profile("hdl64-rings")).image;
  const auto elevation = project(scan, nullptr, sensor_profile("hdl64")).image;
  for (int pixel = 0; pixel < rings.pixels(); ++pixel) {
    if (rings.has_return(pixel)) {
      ASSERT_EQ(laser[std::size_t(rings.point_index[std::size_t(pixel)])], pixel / 1024) << pixel;
    }
  }
  // The elevation projection splits the wandering lasers over rows and leaves holes; by laser every
  // row holds its own (the missing returns aside: about 80 % of its pixels).
  auto empty_rows = [](const RangeImage& image, double below) {
    int rows = 0;
    for (int row = 0; row < image.height; ++row) {
      int filled = 0;
      for (int col = 0; col < image.width; ++col) filled += image.has_return(row * image.width + col);
      rows += filled < below * image.width;
    }
    return rows;
  };
  EXPECT_EQ(empty_rows(rings, 0.7), 0);
  EXPECT_GT(empty_rows(elevation, 0.7), 0);
  EXPECT_GT(rings.returns(), elevation.returns());
  // Half the height: two lasers a row, the upper one's row first.
  const auto half = project(scan, nullptr, sensor_profile("hdl64-rings"), 32, 1024).image;
  for (int pixel = 0; pixel < half.pixels(); pixel += 7) {
    if (half.has_return(pixel)) {
      ASSERT_EQ(laser[std::size_t(half.point_index[std::size_t(pixel)])] / 2, pixel / 1024) << pixel;
    }
  }
}

TEST(ScanOrderRows, LasersThatBeginBeforeTheScansFirstPointOrStepBackAcrossTheCutKeepTheirRows) {
  // The first laser's returns begin 8 deg past the cut (as KITTI 00's often do), and each other
  // laser's second point lies 0.3 deg before the cut (the azimuth's jitter).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0, 1);
  Scan scan;
  std::vector<std::int32_t> laser;
  auto add = [&](int b, double azimuth_deg, double elevation_deg) {
    const double azimuth = azimuth_deg * kPi / 180, pitch = elevation_deg * kPi / 180, r = 3 + 60 * unit(rng);
    scan.push_back({float(r * std::cos(pitch) * std::cos(azimuth)), float(r * std::cos(pitch) * std::sin(azimuth)),
                    float(r * std::sin(pitch)), 0.f});
    laser.push_back(b);
  };
  const double cut = 4.0;
  for (int b = 0; b < 64; ++b) {
    const double elevation = 2.0 - 26.0 * b / 63;
    for (int k = 0; k < 2000; ++k) {
      const double step = 360.0 * k / 2000;
      if (b == 0 && step < 8.0) continue;
      add(b, cut + step, elevation + 0.3 * (unit(rng) - 0.5));
      if (b > 0 && k == 0) add(b, cut - 0.3, elevation + 0.3 * (unit(rng) - 0.5));
    }
  }
  const auto rows = scan_order_rows(scan, 64);
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) wrong += rows[i] != laser[i];
  // Without the moved cut, 8 deg of each of 63 lasers (about 2,800 points) fall a row too high;
  // the cut is found to a step (0.25 deg: about 2 points a laser).
  EXPECT_LE(wrong, 63u * 3) << wrong;
}

TEST(ScanOrderRows, RealPointsJustBeforeTheFirstPointsAzimuthKeepTheirLaser) {
  // KITTI 00 frame 20's first point lies 9 deg past the forward direction: the points of each
  // laser between the two are the laser's own, not the one above's.
  const auto scan = read_bin(test::kitti_frames() / "velodyne" / "000020.bin");
  const auto rows = scan_order_rows(scan, 64);
  auto azimuth = [&](std::size_t i) { return std::atan2(double(scan[i].y), double(scan[i].x)) * 180 / kPi; };
  auto elevation = [&](std::size_t i) {
    return std::atan2(double(scan[i].z), std::hypot(double(scan[i].x), double(scan[i].y)));
  };
  std::vector<std::vector<double>> of(64);
  for (std::size_t i = 0; i < scan.size(); ++i) of[std::size_t(rows[i])].push_back(elevation(i));
  std::vector<double> median(64);
  for (std::size_t b = 0; b < 64; ++b) {
    std::nth_element(of[b].begin(), of[b].begin() + std::ptrdiff_t(of[b].size() / 2), of[b].end());
    median[b] = of[b][of[b].size() / 2];
  }
  const double first = azimuth(0);
  ASSERT_GT(first, 5.0);
  // The share of points nearest their own laser's median (of it and its neighbours'), in degrees
  // [from, to) before the first point's azimuth. The lasers' elevations wander, so it is well
  // under 1 anywhere; a laser's sector that fell to the laser above would be near 0.
  auto own_share = [&](double from, double to) {
    std::size_t in_sector = 0, own = 0;
    for (std::size_t i = 0; i < scan.size(); ++i) {
      double before = first - azimuth(i);
      before -= 360 * std::floor(before / 360);
      if (!(before >= from && before < to) || rows[i] == 0 || rows[i] == 63) continue;
      const auto b = std::size_t(rows[i]);
      const double e = elevation(i), mine = std::fabs(e - median[b]);
      ++in_sector;
      own += mine <= std::fabs(e - median[b - 1]) && mine <= std::fabs(e - median[b + 1]);
    }
    EXPECT_GT(in_sector, 500u);
    return double(own) / double(std::max<std::size_t>(in_sector, 1));
  };
  const double sector = own_share(0.5, 8.5), elsewhere = own_share(90, 270);
  EXPECT_GT(sector, elsewhere - 0.1) << sector << " against " << elsewhere;
}

TEST(ScanOrderRows, AScanNotStoredLaserByLaserIsRefused) {
  std::vector<std::int32_t> laser;
  auto scan = laser_by_laser(64, 9.0, laser);
  EXPECT_ERROR_MENTIONS(scan_order_rows(scan, 32), "gives 64 lasers, not 32");
  std::shuffle(scan.begin(), scan.end(), std::mt19937(5));
  EXPECT_ERROR_MENTIONS(project(scan, nullptr, sensor_profile("hdl64-rings")), "not a raw scan stored laser by laser");
  EXPECT_TRUE(scan_order_rows({}, 64).empty());
  EXPECT_EQ(scan_order_rows({{0, 0, 5, 0}}, 64), std::vector<std::int32_t>{-1});  // no azimuth: in no row, not refused
  EXPECT_ERROR_MENTIONS(scan_order_rows({{5, 0, 0, 0}}, 64), "gives 1 laser, not 64");
  // Points without an azimuth are in no row and do not end a laser.
  scan = laser_by_laser(64, 9.0, laser);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  scan.insert(scan.begin() + 5000, {{nan, 0, 0, 0}, {0, 0, 3, 0}});
  const auto rows = scan_order_rows(scan, 64);
  EXPECT_EQ(rows[5000], -1);
  EXPECT_EQ(rows[5001], -1);
  EXPECT_EQ(rows[5002], laser[5000]);
}

TEST(ScanOrderRows, RealKittiScansGive64LasersTopToBottomAndFewerHoles) {
  for (const char* frame : {"000000.bin", "000001.bin", "000002.bin"}) {
    const auto scan = read_bin(test::kitti_sample() / "velodyne" / frame);
    const auto rows = scan_order_rows(scan, 64);
    // The oracle: each laser's median elevation, which the order alone does not know, falls from
    // the first laser to the last.
    std::vector<std::vector<double>> elevation(64);
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const auto& p = scan[i];
      elevation[std::size_t(rows[i])].push_back(std::atan2(double(p.z), std::hypot(double(p.x), double(p.y))));
    }
    double above = std::numeric_limits<double>::infinity();
    for (auto& e : elevation) {
      ASSERT_GT(e.size(), 500u) << frame;
      std::nth_element(e.begin(), e.begin() + std::ptrdiff_t(e.size() / 2), e.end());
      const double median = e[e.size() / 2];
      EXPECT_LT(median, above) << frame;
      above = median;
    }
    // The paper's sparse image (16 x 128): by laser, under half the elevation projection's holes.
    auto options = ImageOptions::sparse("hdl64");
    const auto by_elevation = project_image(scan, nullptr, options).image;
    options.sensor = sensor_profile("hdl64-rings");
    const auto by_laser = project_image(scan, nullptr, options).image;
    EXPECT_LT(2 * (by_laser.pixels() - by_laser.returns()), by_elevation.pixels() - by_elevation.returns()) << frame;
  }
}

}  // namespace
}  // namespace glidr::data
