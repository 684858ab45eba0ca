// Object-level voting of the mask (mask/object_vote.hpp): the objects against a brute-force
// connectivity oracle, the vote on a hand-built street, and on a real KITTI frame whose true mask
// is corrupted at random.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.hpp"
#include "data/kitti.hpp"
#include "data/semantic_kitti.hpp"
#include "mask/dynamic_mask.hpp"
#include "mask/mask_quality.hpp"
#include "mask/object_vote.hpp"
#include "test_util.hpp"

namespace glidr::mask {
namespace {

/// Brute force: points i and j are joined when their voxels touch (every index within 1), and
/// the relation is closed transitively by repeated sweeps over all pairs.
std::vector<int> oracle_objects(const Scan& scan, const std::vector<std::uint8_t>& member, float voxel) {
  const std::size_t n = scan.size();
  std::vector<int> id(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    if (member[i] && std::isfinite(scan[i].x) && std::isfinite(scan[i].y) && std::isfinite(scan[i].z)) id[i] = int(i);
  const auto cell = [&](std::size_t i) {
    return Eigen::Vector3i(int(std::floor(scan[i].x / voxel)), int(std::floor(scan[i].y / voxel)),
                           int(std::floor(scan[i].z / voxel)));
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        if (id[i] < 0 || id[j] < 0 || id[j] <= id[i]) continue;
        if ((cell(i) - cell(j)).cwiseAbs().maxCoeff() <= 1) id[j] = id[i], changed = true;
      }
  }
  return id;
}

TEST(ObjectIds, MatchBruteForceConnectivity) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> centre(-6.f, 6.f), spread(-0.7f, 0.7f);
  std::bernoulli_distribution in(0.85);
  for (int trial = 0; trial < 5; ++trial) {
    Scan scan;
    std::vector<std::uint8_t> member;
    for (int blob = 0; blob < 12; ++blob) {
      const float cx = centre(rng), cy = centre(rng), cz = 0.3f * centre(rng);
      for (int k = 0; k < 25; ++k) {
        scan.push_back({cx + spread(rng), cy + spread(rng), cz + spread(rng), 0.f});
        member.push_back(in(rng));
      }
    }
    scan.push_back({NAN, 0.f, 0.f, 0.f});  // not finite: in no object
    member.push_back(1);
    std::int32_t objects = 0;
    const auto ids = object_ids(scan, member, 0.4f, objects);
    const auto oracle = oracle_objects(scan, member, 0.4f);
    ASSERT_EQ(ids.back(), -1);
    EXPECT_GT(objects, 5);
    for (std::size_t i = 0; i < scan.size(); ++i) {
      ASSERT_EQ(ids[i] < 0, oracle[i] < 0) << i;
      ASSERT_LT(ids[i], objects);
      for (std::size_t j = 0; j < i; ++j) {
        if (ids[i] < 0 || ids[j] < 0) continue;
        ASSERT_EQ(ids[i] == ids[j], oracle[i] == oracle[j]) << i << " " << j;
      }
    }
  }
}

/// Points every 0.1 m over the faces of an axis-aligned box [x0, x1] x [y0, y1] x [z0, z1].
void add_box(Scan& scan, float x0, float x1, float y0, float y1, float z0, float z1) {
  for (float x = x0; x <= x1 + 1e-4f; x += 0.1f)
    for (float y = y0; y <= y1 + 1e-4f; y += 0.1f)
      for (float z = z0; z <= z1 + 1e-4f; z += 0.1f) {
        const bool face = x < x0 + 0.05f || x > x1 - 0.05f || y < y0 + 0.05f || y > y1 - 0.05f || z > z1 - 0.05f;
        if (face) scan.push_back({x, y, z, 0.f});
      }
}

TEST(VoteObjects, AVehicleShapedMajorityTakesItsObjectAndEveryOtherObjectIsStatic) {
  constexpr float ground = -1.7f;
  Scan scan;
  std::vector<std::size_t> first;  // where each part begins
  const auto part = [&](auto&&... box) {
    first.push_back(scan.size());
    add_box(scan, box...);
  };
  part(-20.f, 20.f, -13.f, 10.f, ground, ground);                 // 0: the road (one layer: its top face)
  part(5.f, 9.3f, -3.f, -1.2f, ground + 0.4f, ground + 1.5f);     // 1: a car, 60 % called dynamic
  part(5.f, 9.3f, 2.f, 3.8f, ground + 0.4f, ground + 1.5f);       // 2: a car, 30 % called dynamic
  part(-12.f, -4.f, 3.f, 9.f, ground + 0.4f, ground + 2.5f);      // 3: a hedge 8 x 6 m, 80 % dynamic
  part(-15.f, 15.f, -12.f, -11.8f, ground + 0.4f, ground + 4.f);  // 4: a wall, 20 % dynamic
  part(14.f, 14.4f, 4.f, 4.4f, ground + 0.4f, ground + 1.8f);     // 5: a pedestrian, 55 % dynamic
  part(-3.f, -2.f, 6.f, 7.f, ground + 0.4f, ground + 0.8f);       // 6: a low bush, 10 % dynamic
  first.push_back(scan.size());
  const std::vector<double> called = {0.0, 0.6, 0.3, 0.8, 0.2, 0.55, 0.1};
  std::vector<std::uint32_t> labels(scan.size(), kStaticLabel), before;
  for (std::size_t p = 0; p < called.size(); ++p) {
    const std::size_t n = first[p + 1] - first[p], dynamic = std::size_t(std::lround(called[p] * double(n)));
    for (std::size_t i = 0; i < n; ++i) labels[first[p] + (i * 7919) % n] = i < dynamic ? kDynamicLabel : kStaticLabel;
  }
  labels[first[1]] = kUnlabelled;  // stays so
  before = labels;
  vote_objects(scan, labels);
  const auto count = [&](std::size_t p, std::uint32_t label) {
    return std::count(labels.begin() + std::ptrdiff_t(first[p]), labels.begin() + std::ptrdiff_t(first[p + 1]), label);
  };
  const auto size = [&](std::size_t p) { return std::ptrdiff_t(first[p + 1] - first[p]); };
  EXPECT_EQ(count(0, kStaticLabel), size(0));
  EXPECT_EQ(labels[first[1]], kUnlabelled);
  EXPECT_EQ(count(1, kDynamicLabel), size(1) - 1);
  EXPECT_EQ(count(2, kStaticLabel), size(2));
  EXPECT_EQ(count(3, kStaticLabel), size(3));  // mostly dynamic, but too wide for a vehicle
  EXPECT_EQ(count(4, kStaticLabel), size(4));
  EXPECT_EQ(count(5, kDynamicLabel), size(5));
  EXPECT_EQ(count(6, kStaticLabel), size(6));
  // By shape alone every vehicle-shaped object a metre tall or more is dynamic, whatever its
  // votes; the rest static.
  ObjectVoteOptions by_shape;
  by_shape.rule = ObjectRule::Shape;
  labels = before;
  vote_objects(scan, labels, {}, by_shape);
  EXPECT_EQ(count(0, kStaticLabel), size(0));
  EXPECT_EQ(count(1, kDynamicLabel), size(1) - 1);
  EXPECT_EQ(count(2, kDynamicLabel), size(2));
  EXPECT_EQ(count(3, kStaticLabel), size(3));
  EXPECT_EQ(count(4, kStaticLabel), size(4));
  EXPECT_EQ(count(5, kDynamicLabel), size(5));
  EXPECT_EQ(count(6, kStaticLabel), size(6));  // too low for a pedestrian or a car
  by_shape.shape_min_height = 0.f;
  labels = before;
  vote_objects(scan, labels, {}, by_shape);
  EXPECT_EQ(count(6, kDynamicLabel), size(6));
  // No rule leaves every label as it was.
  ObjectVoteOptions none;
  none.rule = ObjectRule::None;
  labels = before;
  vote_objects(scan, labels, {}, none);
  EXPECT_EQ(labels, before);
  // Without the ground test the road joins every object into one (at 0.4 m voxels, which bridge
  // the 0.4 m gap under the objects), which is not vehicle-shaped, and whose majority is static.
  ObjectVoteOptions no_ground;
  no_ground.ground.max_height = -1.f;
  no_ground.voxel = 0.4f;
  labels = before;
  vote_objects(scan, labels, {}, no_ground);
  EXPECT_EQ(std::count(labels.begin(), labels.end(), kDynamicLabel), 0);
}

TEST(VoteObjects, ALorryOverAReflectionIsStillAVehicle) {
  constexpr float ground = -1.7f;
  Scan scan;
  add_box(scan, -10.f, 10.f, -10.f, 10.f, ground, ground);  // the road
  const std::size_t lorry = scan.size();
  add_box(scan, 2.1f, 9.9f, 3.f, 5.5f, ground + 0.4f, ground + 3.8f);  // 7.8 x 2.5 x 3.8 m
  const std::size_t end = scan.size();
  // Mirrored 2.5 m under the road, in five of the eight 2 m cells under the lorry.
  for (const auto& [cx, cy] : std::vector<std::pair<int, int>>{{1, 1}, {1, 2}, {2, 2}, {3, 1}, {4, 2}})
    for (int k = 0; k < 3; ++k) scan.push_back({2.f * cx + 0.9f + 0.1f * k, 2.f * cy + 1.f, ground - 2.5f, 0.f});
  std::vector<std::uint32_t> labels(scan.size(), kStaticLabel);
  for (std::size_t i = lorry; i < end; ++i) labels[i] = i % 3 ? kDynamicLabel : kStaticLabel;
  const auto before = labels;
  vote_objects(scan, labels);
  EXPECT_EQ(std::count(labels.begin() + std::ptrdiff_t(lorry), labels.begin() + std::ptrdiff_t(end), kDynamicLabel),
            std::ptrdiff_t(end - lorry));
  // Measured from the reflections (most of its points' cells) it is 6.3 m high: too tall.
  ObjectVoteOptions lowest_point;
  lowest_point.ground.max_drop = INFINITY;
  labels = before;
  vote_objects(scan, labels, {}, lowest_point);
  EXPECT_EQ(std::count(labels.begin() + std::ptrdiff_t(lorry), labels.begin() + std::ptrdiff_t(end), kDynamicLabel), 0);
}

TEST(VoteObjects, RestoresACorruptedTrueMaskOnARealFrame) {
  const auto scan = data::read_bin(test::kitti_sample() / "velodyne/000000.bin");
  const auto truth = data::read_labels(test::kitti_sample() / "labels/000000.label", (long long)scan.size());
  // The true mask off the mask's ground (which it calls static), with 30 % of the movable points
  // called static and 5 % of the others dynamic.
  const auto ground = ground_points(scan);
  std::mt19937 rng(11);
  std::bernoulli_distribution missed(0.3), false_alarm(0.05);
  std::vector<std::uint32_t> labels(scan.size(), kStaticLabel);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (ground[i]) continue;
    const bool movable = data::is_movable(data::semantic_id(truth[i]));
    labels[i] = (movable ? !missed(rng) : false_alarm(rng)) ? kDynamicLabel : kStaticLabel;
  }
  MaskQuality corrupted, voted;
  corrupted.add(labels, truth);
  vote_objects(scan, labels, ground);
  voted.add(labels, truth);
  EXPECT_LT(corrupted.iou(), 0.5);
  // The parked cars whole again, the scattered alarms gone: 0.39 -> 0.79.
  EXPECT_GT(voted.iou(), 0.7);
  EXPECT_GT(voted.precision(), corrupted.precision() + 0.2);
  EXPECT_GT(voted.recall(), corrupted.recall() + 0.2);
}

TEST(VoteObjects, RejectsBadInput) {
  Scan scan(3, PointXYZI{1.f, 2.f, 3.f, 0.f});
  std::vector<std::uint32_t> labels(2, kStaticLabel);
  EXPECT_THROW(vote_objects(scan, labels), Error);
  labels.resize(3);
  EXPECT_THROW(vote_objects(scan, labels, std::vector<std::uint8_t>(2, 0)), Error);
  std::int32_t objects = 0;
  EXPECT_THROW(object_ids(scan, std::vector<std::uint8_t>(2, 1), 0.4f, objects), Error);
  EXPECT_THROW(object_ids(scan, std::vector<std::uint8_t>(3, 1), 0.f, objects), Error);
  EXPECT_THROW(object_rule_from_name("majority"), Error);
  EXPECT_EQ(object_rule_from_name("vote"), ObjectRule::Vote);
  EXPECT_EQ(object_rule_from_name("shape"), ObjectRule::Shape);
  EXPECT_EQ(object_rule_from_name("none"), ObjectRule::None);
  for (auto rule : {ObjectRule::None, ObjectRule::Vote, ObjectRule::Shape})
    EXPECT_EQ(object_rule_from_name(object_rule_name(rule)), rule);
  for (bool support : {false, true}) EXPECT_EQ(input_support_from_name(input_support_name(support)), support);
  for (float bad : {0.f, 0.04f, 5.5f, -1.f, NAN, INFINITY}) EXPECT_THROW(object_voxel(bad, "voxel"), Error) << bad;
  EXPECT_EQ(object_voxel(0.2f, "voxel"), 0.2f);
}

}  // namespace
}  // namespace glidr::mask
