// The voxel map: its table against std::map, nearest neighbours against brute force, caps and removal.
#include <map>
#include <tuple>

#include "odometry/voxel_hash_map.hpp"
#include "scene.hpp"
#include "test_util.hpp"

namespace glidr::odometry {
namespace {

using namespace test;

// ---- Voxel map --------------------------------------------------------------------------------

TEST(VoxelTable, AgreesWithStdMapUnderRandomInsertsAndErases) {
  // Coordinates from a small range pack keys into long probe runs, which erase must keep intact.
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> coord(-6, 6), op(0, 2);
  VoxelTable table;
  std::map<std::tuple<int, int, int>, std::uint32_t> reference;
  for (std::uint32_t i = 0; i < 20000; ++i) {
    const Voxel v{coord(rng), coord(rng), coord(rng)};
    const auto key = std::make_tuple(v.x, v.y, v.z);
    if (op(rng) == 0) {
      table.erase(v);
      reference.erase(key);
    } else {
      const bool fresh = reference.emplace(key, i).second;
      EXPECT_EQ(table.emplace(v, i).second, fresh);
    }
    ASSERT_EQ(table.size(), reference.size());
  }
  for (int x = -6; x <= 6; ++x) {
    for (int y = -6; y <= 6; ++y) {
      for (int z = -6; z <= 6; ++z) {
        const auto it = reference.find({x, y, z});
        EXPECT_EQ(table.find({x, y, z}), it == reference.end() ? VoxelTable::kNone : it->second);
      }
    }
  }
}

TEST(VoxelHashMap, NearestIsTheBruteForceNearestOverTheNeighbouringVoxels) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  VoxelHashMap map(1.0, 20);
  Points3d cloud;
  for (int i = 0; i < 3000; ++i)
    cloud.push_back(Eigen::Vector3d{u(rng), u(rng), u(rng)});  // braces: drawn left to right
  map.add_points(cloud);
  const Points3d stored = map.point_cloud();
  EXPECT_EQ(stored.size(), map.points());
  EXPECT_LT(stored.size(), cloud.size());  // 512 voxels of at most 20 points
  for (int q = 0; q < 300; ++q) {
    const Eigen::Vector3d query{u(rng), u(rng), u(rng)};  // braces: in order
    const Voxel c = voxel_of(query, 1.0);
    double best = 1e300;
    for (const auto& p : stored) {
      const Voxel v = voxel_of(p, 1.0);
      if (std::abs(v.x - c.x) <= 1 && std::abs(v.y - c.y) <= 1 && std::abs(v.z - c.z) <= 1)
        best = std::min(best, (p - query).squaredNorm());
    }
    Eigen::Vector3d nearest;
    double d2 = 0.0;
    ASSERT_TRUE(map.nearest(query, nearest, d2));
    EXPECT_NEAR(d2, best, 1e-5);
  }
  Eigen::Vector3d nearest;
  double d2 = 0.0;
  EXPECT_FALSE(map.nearest({50.0, 0.0, 0.0}, nearest, d2));
}

TEST(VoxelHashMap, CapsPointsPerVoxelAndKeepsThemApart) {
  VoxelHashMap map(1.0, 5);  // spacing sqrt(1/5) = 0.447 m
  map.add_points({{0.1, 0.1, 0.1},
                  {0.2, 0.1, 0.1},
                  {0.9, 0.1, 0.1},
                  {0.1, 0.9, 0.1},
                  {0.9, 0.9, 0.1},
                  {0.1, 0.1, 0.9},
                  {0.9, 0.9, 0.9},
                  {0.5, 0.5, 0.5}});
  EXPECT_EQ(map.voxels(), 1u);
  // (0.2, 0.1, 0.1) is 0.1 m from the first point; the 7th and 8th find the voxel full.
  EXPECT_EQ(map.points(), 5u);
  const Points3d p = map.point_cloud();
  EXPECT_NEAR(p[1].x(), 0.9, 1e-6);
}

TEST(VoxelHashMap, RemovesFarVoxelsAndStaysConsistent) {
  VoxelHashMap map(1.0, 20);
  Points3d line;
  for (int i = -50; i <= 50; ++i) line.emplace_back(i + 0.5, 0.5, 0.5);
  map.add_points(line);
  EXPECT_EQ(map.voxels(), 101u);
  map.remove_far_from({10.0, 0.0, 0.0}, 20.0);
  EXPECT_EQ(map.voxels(), 40u);  // x = -9.5 ... 29.5: the points within 20 m
  Eigen::Vector3d nearest;
  double d2 = 0.0;
  for (int i = -50; i <= 50; ++i) {
    const bool kept = (Eigen::Vector3d(i + 0.5, 0.5, 0.5) - Eigen::Vector3d(10, 0, 0)).norm() <= 20.0;
    ASSERT_EQ(map.nearest({i + 0.5, 0.5, 0.5}, nearest, d2) && d2 < 1e-9, kept) << i;
  }
}

}  // namespace
}  // namespace glidr::odometry
