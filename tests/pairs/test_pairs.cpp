// Paired-scan generation on the real SemanticKITTI frames and on simulated sequences.
#include <cmath>
#include <cstring>
#include <map>
#include <unordered_map>

#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "data/scan_order.hpp"
#include "data/semantic_kitti.hpp"
#include "data/sequence.hpp"
#include "pairs/generate.hpp"
#include "pairs/pairs.hpp"
#include "sim/simulate.hpp"
#include "test_util.hpp"

namespace glidr::pairs {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Frame {
  Scan scan;
  std::vector<std::uint32_t> labels;
};
Frame real_frame(int f) {
  const auto seq = data::open_sequence(test::kitti_sample());
  Frame frame{data::read_bin(seq.scans[std::size_t(f)]), {}};
  frame.labels = data::read_labels(seq.labels[std::size_t(f)], (long long)frame.scan.size());
  return frame;
}

/// HDL-64E pixel (64 x 1024) of a point, -1 outside the field of view (REFERENCE.md formula).
int pixel(const PointXYZI& p) {
  const double r = std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z);
  const double v = (1 - (std::asin(p.z / r) - (-25.0 * kPi / 180)) / (28.0 * kPi / 180)) * 64;
  const double u = 0.5 * (1 - std::atan2(p.y, p.x) / kPi) * 1024;
  if (!(v >= 0 && v < 64)) return -1;
  return int(v) * 1024 + std::clamp(int(u), 0, 1023);
}
float range(const PointXYZI& p) { return std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z); }

TEST(Pairs, SectorsSplitTheAzimuthEvenly) {
  EXPECT_EQ(sector_of(-1.f, -0.01f, 8), 0);  // just below -pi
  EXPECT_EQ(sector_of(1.f, 0.01f, 8), 4);    // just above 0
  EXPECT_EQ(sector_of(1.f, -0.01f, 8), 3);
  EXPECT_EQ(sector_of(-1.f, 0.01f, 8), 7);
  EXPECT_EQ(sector_of(0.f, 1.f, 4), 3);  // +pi/2 starts the last quarter
}

TEST(Pairs, RealFramesGiveCleanStaticCopiesAndObjectsMovedIntoTheTarget) {
  const PairOptions options;
  for (int f = 0; f < 3; ++f) {
    const Frame frame = real_frame(f);
    const PairFrame pair = make_pair(frame.scan, frame.labels, options, std::nullopt, 0);
    ASSERT_GE(pair.choice.target, 0) << "frame " << f;
    ASSERT_NE(pair.choice.source, pair.choice.target);
    EXPECT_GT(pair.objects_moved, 0);
    for (auto label : pair.static_labels) ASSERT_FALSE(data::is_movable(data::semantic_id(label)));

    // Movable points of the dynamic copy: objects whose centroid is in the target sector only.
    std::map<std::uint32_t, std::pair<double, double>> sums;
    std::map<std::uint32_t, int> counts;
    std::vector<int> inserted_pixels;
    std::unordered_map<int, float> nearest_inserted;
    for (std::size_t i = 0; i < pair.dynamic_points.size(); ++i) {
      if (!data::is_movable(data::semantic_id(pair.dynamic_labels[i]))) continue;
      const auto& p = pair.dynamic_points[i];
      sums[pair.dynamic_labels[i]].first += p.x;
      sums[pair.dynamic_labels[i]].second += p.y;
      ++counts[pair.dynamic_labels[i]];
      const int px = pixel(p);
      if (px < 0) continue;
      auto [it, fresh] = nearest_inserted.emplace(px, range(p));
      if (!fresh) it->second = std::min(it->second, range(p));
    }
    EXPECT_EQ(int(counts.size()), pair.objects_moved);
    for (const auto& [label, sum] : sums) {
      EXPECT_EQ(sector_of(float(sum.first / counts[label]), float(sum.second / counts[label]), 8), pair.choice.target);
    }
    // No static point survives behind an inserted object's pixel.
    for (std::size_t i = 0; i < pair.dynamic_points.size(); ++i) {
      if (data::is_movable(data::semantic_id(pair.dynamic_labels[i]))) continue;
      const int px = pixel(pair.dynamic_points[i]);
      const auto it = nearest_inserted.find(px);
      if (it != nearest_inserted.end()) {
        ASSERT_LE(range(pair.dynamic_points[i]), it->second + 1e-3f) << "frame " << f;
      }
    }
    EXPECT_GT(pair.points_occluded, 0u);
    EXPECT_EQ(pair.dynamic_points.size() + pair.points_occluded, pair.static_points.size() + pair.points_moved);
  }
}

/// The bits of a point's coordinates, to find it again in a copy.
std::uint64_t key(const PointXYZI& p) {
  std::uint32_t x, y, z;
  std::memcpy(&x, &p.x, 4);
  std::memcpy(&y, &p.y, 4);
  std::memcpy(&z, &p.z, 4);
  return (std::uint64_t(x) * 1000003u ^ std::uint64_t(y)) * 1000033u ^ std::uint64_t(z);
}

TEST(Pairs, ByLaserEveryPointKeepsTheLaserThatMeasuredItAndTheCopyIsStoredLaserByLaser) {
  PairOptions options;
  options.sensor = data::sensor_profile("hdl64-rings");
  for (int f = 0; f < 3; ++f) {
    const Frame frame = real_frame(f);
    const auto lasers = data::scan_order_rows(frame.scan, 64);  // of the raw scan, as it was stored
    const PairFrame pair = make_pair(frame.scan, frame.labels, options, std::nullopt, 0);
    ASSERT_GE(pair.choice.target, 0) << "frame " << f;
    // What each copy's point was measured by: a static point is the raw one, a moved one the raw
    // one rotated by the sectors' angle (found by its coordinates' bits).
    const float angle = float(2 * kPi * (pair.choice.target - pair.choice.source) / 8);
    std::unordered_map<std::uint64_t, std::int32_t> measured_by;
    for (std::size_t i = 0; i < frame.scan.size(); ++i) {
      const auto& p = frame.scan[i];
      measured_by[key(p)] = lasers[i];
      if (data::is_movable(data::semantic_id(frame.labels[i]))) {
        const float c = std::cos(angle), s = std::sin(angle);
        measured_by[key({c * p.x - s * p.y, s * p.x + c * p.y, p.z, p.intensity})] = lasers[i];
      }
    }
    // The dynamic copy, read as augment reads a raw scan, gives every point back its laser.
    const auto found = data::scan_order_rows(pair.dynamic_points, 64);
    std::size_t same = 0, moved_same = 0, moved = 0;
    for (std::size_t i = 0; i < pair.dynamic_points.size(); ++i) {
      const auto it = measured_by.find(key(pair.dynamic_points[i]));
      ASSERT_NE(it, measured_by.end());
      same += found[i] == it->second;
      if (data::is_movable(data::semantic_id(pair.dynamic_labels[i]))) {
        ++moved;
        moved_same += found[i] == it->second;
      }
    }
    EXPECT_GT(moved, 100u);
    EXPECT_GE(double(same), 0.999 * double(pair.dynamic_points.size())) << "frame " << f;
    EXPECT_GE(double(moved_same), 0.99 * double(moved)) << "frame " << f;
    // And the static copy is the raw scan's static points in their stored order.
    std::vector<PointXYZI> expected;
    for (std::size_t i = 0; i < frame.scan.size(); ++i)
      if (!data::is_movable(data::semantic_id(frame.labels[i]))) expected.push_back(frame.scan[i]);
    ASSERT_EQ(pair.static_points.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) ASSERT_EQ(key(pair.static_points[i]), key(expected[i]));
  }
}

TEST(Pairs, TheSequenceKeepsOneChoicePerWindowAndWritesThePairLayout) {
  test::TempDir dir;
  GenerateOptions options;
  options.in = test::kitti_sample().parent_path().parent_path();
  options.sequence = "00";
  options.out = dir.path();
  std::vector<FrameReport> reports;
  const auto summary = generate_pairs(options, [&](const FrameReport& r) { reports.push_back(r); });
  ASSERT_EQ(reports.size(), 3u);
  EXPECT_EQ(summary.split, "train");
  for (const auto& r : reports) {
    EXPECT_EQ(r.choice.source, reports[0].choice.source);
    EXPECT_EQ(r.choice.target, reports[0].choice.target);
    EXPECT_GT(r.objects_moved, 0);
  }
  const auto array = data::read_npy(dir / "pairs/train/dynamic/0.npy");
  EXPECT_EQ(array.shape, (std::vector<std::size_t>{3, 3, 64, 128}));
  const auto statics = data::open_sequence(dir / "sequences/00", "static/velodyne");
  EXPECT_EQ(statics.frames(), 3u);
  EXPECT_TRUE(statics.has_labels());
}

TEST(Pairs, ASequenceWithoutMovableObjectsGivesEqualCopiesAndBadLabelsFail) {
  test::TempDir dir;
  std::filesystem::create_directories(dir / "in/sequences/07/velodyne");
  std::filesystem::create_directories(dir / "in/sequences/07/labels");
  const Frame frame = real_frame(0);
  Scan kept;
  std::vector<std::uint32_t> labels;
  for (std::size_t i = 0; i < frame.scan.size(); ++i) {
    if (data::is_movable(data::semantic_id(frame.labels[i]))) continue;
    kept.push_back(frame.scan[i]);
    labels.push_back(frame.labels[i]);
  }
  data::write_bin(dir / "in/sequences/07/velodyne/000000.bin", kept);
  data::write_labels(dir / "in/sequences/07/labels/000000.label", labels);
  GenerateOptions options;
  options.in = dir / "in";
  options.sequence = "07";
  options.out = dir / "out";
  std::vector<FrameReport> reports;
  generate_pairs(options, [&](const FrameReport& r) { reports.push_back(r); });
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0].objects_moved, 0);
  EXPECT_EQ(reports[0].choice.target, -1);
  EXPECT_EQ(data::read_bin(dir / "out/sequences/07/velodyne/000000.bin").size(), kept.size());

  data::write_labels(dir / "in/sequences/07/labels/000000.label", {1, 2, 3});
  EXPECT_ERROR_MENTIONS(generate_pairs(options, [](const FrameReport&) {}), "000000.label", "label count 3");
  std::filesystem::remove_all(dir / "in/sequences/07/labels");
  EXPECT_ERROR_MENTIONS(generate_pairs(options, [](const FrameReport&) {}), "labels", "no labels");
}

std::vector<Eigen::Vector3d> as_vectors(const Scan& scan) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : scan) out.emplace_back(p.x, p.y, p.z);
  return out;
}

TEST(Pairs, OnSimulatedScansTheStaticCopyIsTheTrueStaticTwinMinusWhatObjectsHid) {
  test::TempDir dir;
  sim::SimulateOptions sim;
  sim.out = dir / "sim";
  sim.sequences = 1;
  sim.frames = 3;
  sim::simulate(sim);
  const auto dynamic = data::open_sequence(dir / "sim/sequences/00");
  const auto truth = data::open_sequence(dir / "sim/sequences/00", "static/velodyne");
  for (std::size_t f = 0; f < dynamic.frames(); ++f) {
    const auto scan = data::read_bin(dynamic.scans[f]);
    const auto pair = make_pair(scan, data::read_labels(dynamic.labels[f]), PairOptions{}, std::nullopt, f);
    const auto twin = data::read_bin(truth.scans[f]);
    // Every generated static point is a true static point (both come from the same rays), and
    // the true twin's extra points are those the movable objects hid.
    const double precision = test::fraction_within(as_vectors(twin), as_vectors(pair.static_points), 0.05);
    const double recall = test::fraction_within(as_vectors(pair.static_points), as_vectors(twin), 0.05);
    std::printf("frame %zu: generated static copy %zu points, true twin %zu; precision %.4f, recall %.4f\n", f,
                pair.static_points.size(), twin.size(), precision, recall);
    EXPECT_GT(precision, 0.999);
    EXPECT_LT(recall, 1.0);
    EXPECT_GT(recall, 0.5);
  }
}

}  // namespace
}  // namespace glidr::pairs
