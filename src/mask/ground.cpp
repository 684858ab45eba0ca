#include "mask/ground.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>

#include "core/error.hpp"

namespace glidr::mask {
namespace {

/// Points this far out (metres) or farther are in no cell: their cell index would overflow.
constexpr float kReach = 1e6f;

bool in_reach(const PointXYZI& p) {
  return std::isfinite(p.z) && std::abs(p.x) < kReach && std::abs(p.y) < kReach;  // false for NaN
}

/// A cell's two signed indices packed into 64 bits (as unsigned: no shift of a negative value).
std::uint64_t cell_key(int cx, int cy) { return (std::uint64_t(std::uint32_t(cx)) << 32) | std::uint32_t(cy); }
int cell_x(std::uint64_t key) { return int(std::int32_t(std::uint32_t(key >> 32))); }
int cell_y(std::uint64_t key) { return int(std::int32_t(std::uint32_t(key & 0xFFFFFFFFu))); }

/// The cells' lowest points with reflections set aside: a cell's lowest point more than `max_drop`
/// under the median of its (at least three) occupied neighbours' is not the ground, and the cell
/// takes that median.
std::unordered_map<std::uint64_t, float> set_aside_reflections(const std::unordered_map<std::uint64_t, float>& lowest,
                                                               float max_drop) {
  std::unordered_map<std::uint64_t, float> kept = lowest;
  std::vector<float> around;
  for (auto& [key, z] : kept) {
    around.clear();
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy) {
        const auto it = (dx || dy) ? lowest.find(cell_key(cell_x(key) + dx, cell_y(key) + dy)) : lowest.end();
        if (it != lowest.end()) around.push_back(it->second);
      }
    if (around.size() < 3) continue;
    std::nth_element(around.begin(), around.begin() + std::ptrdiff_t(around.size() / 2), around.end());
    const float median = around[around.size() / 2];
    if (z < median - max_drop) z = median;
  }
  return kept;
}

}  // namespace

std::vector<float> local_ground_heights(const Scan& scan, const GroundOptions& options) {
  std::vector<float> heights(scan.size(), std::numeric_limits<float>::quiet_NaN());
  std::vector<std::uint64_t> keys(scan.size());
  std::unordered_map<std::uint64_t, float> lowest;  // cell -> lowest z in it
  auto cell_of = [&](float v) { return int(std::floor(v / options.cell)); };
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const auto& p = scan[i];
    if (!in_reach(p)) continue;
    keys[i] = cell_key(cell_of(p.x), cell_of(p.y));
    auto [it, inserted] = lowest.try_emplace(keys[i], p.z);
    if (!inserted) it->second = std::min(it->second, p.z);
  }
  if (std::isfinite(options.max_drop)) lowest = set_aside_reflections(lowest, options.max_drop);
  // The local ground height of every occupied cell: the lowest z in its neighbourhood.
  std::unordered_map<std::uint64_t, float> local;
  local.reserve(lowest.size());
  const int r = options.radius_cells;
  for (const auto& [key, z] : lowest) {
    const int cx = cell_x(key), cy = cell_y(key);
    float low = z;
    for (int dx = -r; dx <= r; ++dx) {
      for (int dy = -r; dy <= r; ++dy) {
        const auto it = lowest.find(cell_key(cx + dx, cy + dy));
        if (it != lowest.end()) low = std::min(low, it->second);
      }
    }
    local.emplace(key, low);
  }
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const auto& p = scan[i];
    if (in_reach(p)) heights[i] = local.at(keys[i]);
  }
  return heights;
}

std::vector<std::uint8_t> ground_points(const Scan& scan, const GroundOptions& options) {
  return ground_points(scan, local_ground_heights(scan, options), options);
}

std::vector<std::uint8_t> ground_points(const Scan& scan, const std::vector<float>& heights,
                                        const GroundOptions& options) {
  if (heights.size() != scan.size()) {
    throw Error("ground: " + std::to_string(heights.size()) + " heights for " + std::to_string(scan.size()) +
                " points");
  }
  std::vector<std::uint8_t> ground(scan.size(), 0);
  for (std::size_t i = 0; i < scan.size(); ++i)
    ground[i] = scan[i].z - heights[i] < options.max_height;  // false for NaN
  return ground;
}

}  // namespace glidr::mask
