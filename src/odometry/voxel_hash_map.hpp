#pragma once
// The local map of KISS-ICP (Vizzo et al., RA-L 2023): world points binned in cubic voxels of
// side v, at most N points a voxel, kept only within max_range of the sensor. Its one query is
// the nearest map point among the 27 voxels around a point, the ICP correspondence.
//
// Voxels are found through VoxelTable, an open-addressing hash table (linear probing, at most half
// full, backward-shift deletion) from a voxel's integer coordinates to a block index; a block is a
// fixed run of N point slots in one flat array, so a query touches no linked nodes (and a voxel
// costs N slots of 12 bytes however few points it holds: keep N small, as KISS-ICP's 20).
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace glidr::odometry {

/// Integer voxel coordinates floor(p / v).
struct Voxel {
  std::int32_t x = 0, y = 0, z = 0;
  bool operator==(const Voxel& o) const { return x == o.x && y == o.y && z == o.z; }
};

inline Voxel voxel_of(const Eigen::Vector3d& p, double inverse_voxel_size) {
  return {static_cast<std::int32_t>(std::floor(p.x() * inverse_voxel_size)),
          static_cast<std::int32_t>(std::floor(p.y() * inverse_voxel_size)),
          static_cast<std::int32_t>(std::floor(p.z() * inverse_voxel_size))};
}

/// Voxel -> 32-bit value, open addressing. find() may run concurrently with other find()s.
class VoxelTable {
 public:
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;

  /// The value stored for `key`, or kNone.
  std::uint32_t find(const Voxel& key) const;
  /// Stores key -> value unless `key` is present; returns the value now stored and whether it
  /// was inserted (as std::unordered_map::emplace).
  std::pair<std::uint32_t, bool> emplace(const Voxel& key, std::uint32_t value);
  /// Overwrites the value of a key that is present.
  void assign(const Voxel& key, std::uint32_t value);
  void erase(const Voxel& key);
  /// Makes room for `keys` keys without rehashing.
  void reserve(std::size_t keys);
  void clear();
  std::size_t size() const { return size_; }

 private:
  struct Slot {
    Voxel key;
    std::uint32_t value = kNone;  // kNone: empty slot
  };
  std::size_t home(const Voxel& key) const;
  std::size_t probe(const Voxel& key) const;  // the key's slot, or the empty slot ending its run
  void rehash(std::size_t capacity);

  std::vector<Slot> slots_;  // a power of two long
  std::size_t size_ = 0;
  int shift_ = 64;  // home = (hash * golden) >> shift_
};

class VoxelHashMap {
 public:
  /// `max_points_per_voxel` is at most 255.
  VoxelHashMap(double voxel_size, int max_points_per_voxel);

  /// Inserts world points: a point opens its voxel, or joins it while the voxel holds fewer than
  /// N points and none nearer than sqrt(v^2 / N) (KISS-ICP's map resolution).
  void add_points(const std::vector<Eigen::Vector3d>& points_world);
  /// Drops every voxel whose first point is farther than `max_distance` from `origin`.
  void remove_far_from(const Eigen::Vector3d& origin, double max_distance);

  /// The nearest map point to `query` in the 27 voxels around it, and its squared distance;
  /// false when those voxels are empty. Safe to call from many threads at once.
  bool nearest(const Eigen::Vector3d& query, Eigen::Vector3d& nearest, double& distance_sq) const;

  /// The map points within `radius` (at most the voxel size) of `query`, appended to `out`; how
  /// many. Safe to call from many threads at once.
  std::size_t neighbours(const Eigen::Vector3d& query, double radius, std::vector<Eigen::Vector3d>& out) const;

  std::vector<Eigen::Vector3d> point_cloud() const;
  std::size_t voxels() const { return keys_.size(); }
  std::size_t points() const;
  bool empty() const { return keys_.empty(); }
  void clear();
  double voxel_size() const { return voxel_size_; }
  int max_points_per_voxel() const { return max_points_; }

 private:
  const Eigen::Vector3f* block(std::size_t b) const { return points_.data() + b * std::size_t(max_points_); }
  /// Calls f(point) for every map point in the 27 voxels around voxel `c`.
  template <typename F>
  void for_each_point_around(const Voxel& c, F&& f) const {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::uint32_t b = table_.find({c.x + dx, c.y + dy, c.z + dz});
          if (b == VoxelTable::kNone) continue;
          const Eigen::Vector3f* pts = block(b);
          for (int i = 0, n = counts_[b]; i < n; ++i) f(pts[i]);
        }
  }
  void remove_block(std::size_t b);

  double voxel_size_, inverse_voxel_size_;
  int max_points_;
  double min_spacing_sq_;  // v^2 / N
  VoxelTable table_;
  // Block b: voxel keys_[b] holding counts_[b] points at points_[b * N, b * N + counts_[b]).
  // Stored as float: 12 bytes a point keeps a block in few cache lines; at 1 km from the origin
  // a float still resolves 0.1 mm.
  std::vector<Voxel> keys_;
  std::vector<std::uint8_t> counts_;
  std::vector<Eigen::Vector3f> points_;
};

}  // namespace glidr::odometry
