// Ground removal and the dynamic mask on an analytic scene (a street with a wall and a car's rear
// face, ray cast exactly here) and on the real KITTI frame with its labels; mask quality by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "core/error.hpp"
#include "data/kitti.hpp"
#include "data/projection.hpp"
#include "data/scan_order.hpp"
#include "data/semantic_kitti.hpp"
#include "mask/dynamic_mask.hpp"
#include "mask/ground.hpp"
#include "mask/mask_quality.hpp"
#include "test_util.hpp"

namespace glidr::mask {
namespace {

constexpr float kGroundZ = -1.7f;

/// Rays of an HDL-64-like pattern (64 beams over +2..-24 deg, 2048 azimuths) against the ground
/// z = -1.7, a wall x = 20 (|y| < 30, z < 5), with `car` a car's rear face x = 10 (|y| < 1,
/// 0.35 m above the road up to z = -0.2), and with `pole` a pole 0.12 m wide at x = 12 up to
/// z = 3, at an azimuth half-way between two columns of the sparse 16 x 128 image (y = -6.79:
/// full columns 595-596 of 1,024, the sparse image keeping every 8th). Labels: 40 road,
/// 50 building, 10 car, 80 pole.
Scan ray_cast(bool car, std::vector<std::uint32_t>& labels, bool pole = false) {
  Scan scan;
  labels.clear();
  constexpr double kPi = 3.14159265358979323846;
  for (int b = 0; b < 64; ++b) {
    const double pitch = (2.0 - 26.0 * b / 63.0) * kPi / 180;
    for (int a = 0; a < 2048; ++a) {
      const double yaw = 2 * kPi * a / 2048;
      const Eigen::Vector3d d(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
      double best = 80;
      std::uint32_t label = 0;
      if (d.z() < 0 && kGroundZ / d.z() < best) best = kGroundZ / d.z(), label = data::semantic::kRoad;
      auto plane = [&](double x, double y, double half_width, double bottom, double top, std::uint32_t id) {
        if (d.x() <= 0) return;
        const double t = x / d.x();
        const Eigen::Vector3d p = t * d;
        if (t < best && std::abs(p.y() - y) < half_width && p.z() < top && p.z() > bottom) best = t, label = id;
      };
      plane(20, 0, 30, kGroundZ, 5, data::semantic::kBuilding);
      if (car) plane(10, 0, 1, kGroundZ + 0.35, -0.2, data::semantic::kCar);
      if (pole) plane(12, -6.79, 0.06, kGroundZ, 3, data::semantic::kPole);
      if (label == 0) continue;
      const Eigen::Vector3d p = best * d;
      scan.push_back({float(p.x()), float(p.y()), float(p.z()), 0.5f});
      labels.push_back(label);
    }
  }
  return scan;
}

/// The node image of a scan's sparse projection, and its valid flags.
struct NodeImage {
  std::vector<float> xyz;
  std::vector<std::uint8_t> valid;
  StaticScan view(int h, int w) const { return {{xyz.data(), valid.data(), h, w}, nullptr, {}}; }
};

NodeImage node_image(const data::RangeImage& image) {
  NodeImage n;
  for (int p = 0; p < image.pixels(); ++p) {
    n.xyz.insert(n.xyz.end(), {image.x[p], image.y[p], image.z[p]});
    n.valid.push_back(image.has_return(p));
  }
  return n;
}

TEST(Ground, FindsTheRoadAndNotTheCarOrTheWall) {
  std::vector<std::uint32_t> labels;
  const auto scan = ray_cast(true, labels);
  const auto ground = ground_points(scan);
  std::size_t road = 0, road_ground = 0, raised = 0, raised_ground = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (labels[i] == data::semantic::kRoad) {
      ++road, road_ground += ground[i];
    } else if (scan[i].z > kGroundZ + 0.5f) {
      ++raised, raised_ground += ground[i];
    }
  }
  EXPECT_EQ(road_ground, road);
  EXPECT_GT(raised, 1000u);
  EXPECT_EQ(raised_ground, 0u);
}

TEST(Ground, FollowsAGentleSlope) {
  Scan slope;
  for (int i = -30; i <= 30; ++i)
    for (int j = -30; j <= 30; ++j) slope.push_back({i * 0.5f, j * 0.5f, kGroundZ + 0.05f * i * 0.5f, 0.f});
  const auto ground = ground_points(slope);
  EXPECT_EQ(std::count(ground.begin(), ground.end(), 1), std::ptrdiff_t(slope.size()));
}

TEST(Ground, AReflectionUnderTheRoadIsSetAsideOnlyWhenAsked) {
  // A flat road 20 x 20 m, a few points mirrored 2.2 m under it in one cell, and a sunken lane
  // (four cells wide, 1.5 m down) that is real ground and must stay so.
  Scan scan;
  for (int i = -40; i < 40; ++i)
    for (int j = -40; j < 40; ++j) {
      const float x = i * 0.25f + 0.1f, y = j * 0.25f + 0.1f;
      scan.push_back({x, y, x >= 4.f && x < 8.f ? kGroundZ - 1.5f : kGroundZ, 0.f});
    }
  const std::size_t road = scan.size();
  for (int k = 0; k < 3; ++k) scan.push_back({-5.5f + 0.1f * k, 2.5f, kGroundZ - 2.2f, 0.f});
  GroundOptions despiked;
  despiked.max_drop = 1.f;
  despiked.radius_cells = 0;
  GroundOptions plain = despiked;
  plain.max_drop = INFINITY;
  const auto kept = ground_points(scan, plain), set_aside = ground_points(scan, despiked);
  const auto in_cell = [](const PointXYZI& p) { return p.x >= -6.f && p.x < -5.f && p.y >= 2.f && p.y < 3.f; };
  std::size_t cell_road = 0, cell_kept = 0, cell_set_aside = 0, other_set_aside = 0;
  for (std::size_t i = 0; i < road; ++i) {
    if (in_cell(scan[i])) {
      ++cell_road, cell_kept += kept[i], cell_set_aside += set_aside[i];
    } else {
      other_set_aside += set_aside[i];
    }
  }
  EXPECT_EQ(cell_road, 16u);
  EXPECT_EQ(cell_kept, 0u);  // 2.2 m over the reflection: not ground
  EXPECT_EQ(cell_set_aside, cell_road);
  EXPECT_EQ(other_set_aside, road - cell_road);  // the sunken lane too
}

TEST(Ground, PointsOutOfReachOrNotFiniteAreInNoCell) {
  Scan scan = {{1.f, 1.f, kGroundZ, 0.f},
               {3e9f, 1.f, kGroundZ - 5.f, 0.f},
               {1.f, NAN, kGroundZ, 0.f},
               {1.2f, 1.f, INFINITY, 0.f}};
  const auto heights = local_ground_heights(scan);
  EXPECT_EQ(heights[0], kGroundZ);  // the far point's low z is in no cell near it
  EXPECT_TRUE(std::isnan(heights[1]) && std::isnan(heights[2]) && std::isnan(heights[3]));
  EXPECT_EQ(ground_points(scan, heights, {}), (std::vector<std::uint8_t>{1, 0, 0, 0}));
  EXPECT_THROW(ground_points(scan, std::vector<float>(2, 0.f), {}), Error);
}

TEST(Ground, MatchesTheRealFramesGroundClasses) {
  const auto scan = data::read_bin(test::kitti_sample() / "velodyne/000000.bin");
  const auto labels = data::read_labels(test::kitti_sample() / "labels/000000.label", (long long)scan.size());
  const auto ground = ground_points(scan);
  std::size_t road = 0, road_ground = 0, cars = 0, car_ground = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const auto id = data::semantic_id(labels[i]);
    if (id == data::semantic::kRoad) ++road, road_ground += ground[i];
    if (id == data::semantic::kCar) ++cars, car_ground += ground[i];
  }
  EXPECT_GT(double(road_ground) / double(road), 0.9);
  EXPECT_LT(double(car_ground) / double(cars), 0.25);
}

TEST(DynamicMask, APerfectStaticOutputRevealsTheCar) {
  std::vector<std::uint32_t> labels, static_labels;
  const auto dynamic = ray_cast(true, labels);
  const auto target = ray_cast(false, static_labels);
  const auto options = data::ImageOptions::sparse();
  const auto perfect = node_image(data::project_image(target, nullptr, options).image);
  const auto mask = dynamic_mask(dynamic, sparse_coordinates(dynamic, options), perfect.view(16, 128));
  MaskQuality quality;
  quality.add(mask.labels, labels);
  EXPECT_GT(quality.recall(), 0.95);
  EXPECT_GT(quality.precision(), 0.95);
  EXPECT_GT(mask.ground, 10000u);
  // Returning the input unchanged explains the car's sampled pixels: only the raw car points
  // beyond its last sampled column, in front of wall samples, are found.
  const auto identity = node_image(data::project_image(dynamic, nullptr, options).image);
  MaskQuality blind;
  blind.add(dynamic_mask(dynamic, sparse_coordinates(dynamic, options), identity.view(16, 128)).labels, labels);
  EXPECT_LT(blind.recall(), 0.4);
}

TEST(DynamicMask, TheInputsSupportKeepsAPoleTheSparseImageMissed) {
  // The pole is static (in both scans) but between two sampled columns, so neither the input nor
  // a perfect static output has it: its raw points lie 8 m in front of the wall samples.
  std::vector<std::uint32_t> labels, static_labels;
  const auto dynamic = ray_cast(true, labels, true);
  const auto target = ray_cast(false, static_labels, true);
  const auto options = data::ImageOptions::sparse();
  const auto perfect = node_image(data::project_image(target, nullptr, options).image);
  const auto input = node_image(data::project_image(dynamic, nullptr, options).image);
  const auto where = sparse_coordinates(dynamic, options);
  const auto pole_dynamic = [&](const DynamicMask& mask) {
    std::size_t pole = 0, called = 0;
    for (std::size_t i = 0; i < labels.size(); ++i)
      if (labels[i] == data::semantic::kPole) ++pole, called += mask.labels[i] == kDynamicLabel;
    EXPECT_GT(pole, 30u);
    return double(called) / double(pole);
  };
  MaskOptions unsupported;
  unsupported.input_support = false;
  StaticScan output = perfect.view(16, 128);
  output.input = {input.xyz.data(), input.valid.data(), 16, 128};
  EXPECT_GT(pole_dynamic(dynamic_mask(dynamic, where, output, unsupported)), 0.8);
  const auto mask = dynamic_mask(dynamic, where, output);
  EXPECT_EQ(pole_dynamic(mask), 0.0);
  MaskQuality quality;  // the car, which the input holds in front of the wall, is still found
  quality.add(mask.labels, labels);
  EXPECT_GT(quality.recall(), 0.9);
  EXPECT_GT(quality.precision(), 0.95);
  // Without the input there is nothing to support: the test is not made.
  EXPECT_GT(pole_dynamic(dynamic_mask(dynamic, where, perfect.view(16, 128))), 0.8);
  output.input.width = 64;
  EXPECT_THROW(dynamic_mask(dynamic, where, output), Error);
}

TEST(DynamicMask, RejectsCoordinatesThatDoNotMatchTheScan) {
  std::vector<std::uint32_t> labels;
  const auto scan = ray_cast(false, labels);
  const auto image = node_image(data::project_image(scan, nullptr, data::ImageOptions::sparse()).image);
  PixelCoordinates none;
  EXPECT_THROW(dynamic_mask(scan, none, image.view(16, 128)), Error);
}

TEST(DynamicMask, ScanOrderRowsPlaceEachRawPointOnItsLasersRow) {
  const auto scan = data::read_bin(test::kitti_sample() / "velodyne" / "000000.bin");
  const auto lasers = data::scan_order_rows(scan, 64);
  // The paper's sparse image, a dense one (stride 1: a 64-row model) and half the rows.
  for (const auto& [height, beam_stride] : {std::pair{64, 4}, {64, 1}, {32, 1}, {32, 2}}) {
    auto options = data::ImageOptions::sparse("hdl64-rings");
    options.height = height;
    options.beam_stride = beam_stride;
    const auto where = sparse_coordinates(scan, options);
    const auto projection = data::project_image(scan, nullptr, options);
    const auto& image = projection.image;
    ASSERT_EQ(projection.lasers, lasers);  // the projection's own, found once
    const auto given = sparse_coordinates(scan, options, &projection.lasers);
    for (std::size_t i = 0; i < scan.size(); ++i) {  // the same coordinates from them (NaN where none)
      ASSERT_TRUE(given.v[i] == where.v[i] || (std::isnan(given.v[i]) && std::isnan(where.v[i]))) << i;
      ASSERT_TRUE(given.u[i] == where.u[i] || (std::isnan(given.u[i]) && std::isnan(where.u[i]))) << i;
    }
    const std::vector<std::int32_t> few(10, 0);
    EXPECT_THROW(sparse_coordinates(scan, options, &few), Error);
    // Each laser lies on one row, the lasers in order from the top, and as many distinct rows as
    // the image has before striding: every row at 64, two lasers a row at 32.
    std::map<std::int32_t, float> row_of;
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const auto [it, first] = row_of.try_emplace(lasers[i], where.v[i]);
      ASSERT_EQ(it->second, where.v[i]) << "laser " << lasers[i] << " spans two rows";
    }
    std::set<float> rows;
    float previous = -1.f;
    for (const auto& [laser, row] : row_of) {
      ASSERT_GE(row, previous) << height << " " << laser;
      previous = row;
      rows.insert(row * float(beam_stride));  // in the unstrided image
    }
    EXPECT_EQ(int(rows.size()), height) << height << " " << beam_stride;
    // Each pixel's winner has that pixel as its nearest row and its column.
    for (int pixel = 0; pixel < image.pixels(); ++pixel) {
      if (!image.has_return(pixel)) continue;
      const auto i = std::size_t(image.point_index[std::size_t(pixel)]);
      ASSERT_EQ(int(std::lround(where.v[i])), pixel / image.width) << height << " " << beam_stride << " " << i;
      ASSERT_EQ(int(std::floor(where.u[i])), pixel % image.width) << height << " " << beam_stride << " " << i;
    }
  }
}

TEST(MaskQuality, HandCounted) {
  MaskQuality q;
  // truth: car car road road; predicted: dyn static dyn static.
  q.add({kDynamicLabel, kStaticLabel, kDynamicLabel, kUnlabelled},
        {data::semantic::kCar, data::semantic::kCar, data::semantic::kRoad, data::semantic::kRoad});
  EXPECT_EQ(q.true_positive, 1);
  EXPECT_EQ(q.false_positive, 1);
  EXPECT_EQ(q.false_negative, 1);
  EXPECT_DOUBLE_EQ(q.precision(), 0.5);
  EXPECT_DOUBLE_EQ(q.recall(), 0.5);
  EXPECT_DOUBLE_EQ(q.iou(), 1.0 / 3);
  EXPECT_THROW(q.add({kStaticLabel}, {}), Error);
  // Another frame's counts add up: one more true positive.
  MaskQuality frame;
  frame.add({kDynamicLabel}, {data::semantic::kCar});
  q.add(frame);
  EXPECT_EQ(q.true_positive, 2);
  EXPECT_EQ(q.false_positive, 1);
  EXPECT_EQ(q.false_negative, 1);
  EXPECT_EQ(q.points, 5);
}

}  // namespace
}  // namespace glidr::mask
