#include "odometry/voxel_hash_map.hpp"

#include <algorithm>
#include <limits>

#include "core/error.hpp"

namespace glidr::odometry {

// ---- VoxelTable -------------------------------------------------------------------------------

std::size_t VoxelTable::home(const Voxel& key) const {
  // The spatial hash of Teschner et al. (2003), spread over all 64 bits by Fibonacci hashing so
  // that the top bits, which pick the slot, depend on every coordinate bit.
  const std::uint64_t h = (std::uint64_t(std::uint32_t(key.x)) * 73856093u) ^
                          (std::uint64_t(std::uint32_t(key.y)) * 19349669u) ^
                          (std::uint64_t(std::uint32_t(key.z)) * 83492791u);
  return std::size_t((h * 0x9E3779B97F4A7C15ull) >> shift_);
}

std::size_t VoxelTable::probe(const Voxel& key) const {
  const std::size_t mask = slots_.size() - 1;
  std::size_t i = home(key);
  while (slots_[i].value != kNone && !(slots_[i].key == key)) i = (i + 1) & mask;
  return i;
}

std::uint32_t VoxelTable::find(const Voxel& key) const {
  if (slots_.empty()) return kNone;
  return slots_[probe(key)].value;
}

std::pair<std::uint32_t, bool> VoxelTable::emplace(const Voxel& key, std::uint32_t value) {
  if (value == kNone) throw Error("VoxelTable: kNone is not a storable value");
  if (2 * (size_ + 1) > slots_.size()) rehash(std::max<std::size_t>(1024, 2 * slots_.size()));
  Slot& slot = slots_[probe(key)];
  if (slot.value != kNone) return {slot.value, false};
  slot.key = key;
  slot.value = value;
  ++size_;
  return {value, true};
}

void VoxelTable::assign(const Voxel& key, std::uint32_t value) {
  Slot& slot = slots_[probe(key)];
  if (slot.value == kNone) throw std::logic_error("VoxelTable::assign: absent key");
  slot.value = value;
}

void VoxelTable::erase(const Voxel& key) {
  if (slots_.empty()) return;
  const std::size_t mask = slots_.size() - 1;
  std::size_t hole = probe(key);
  if (slots_[hole].value == kNone) return;
  // Backward-shift deletion: pull later members of the run into the hole whenever the hole lies
  // cyclically between their home slot and their current slot, so every run stays unbroken.
  for (std::size_t j = (hole + 1) & mask; slots_[j].value != kNone; j = (j + 1) & mask) {
    const std::size_t h = home(slots_[j].key);
    const bool stays = hole <= j ? (hole < h && h <= j) : (hole < h || h <= j);
    if (stays) continue;
    slots_[hole] = slots_[j];
    hole = j;
  }
  slots_[hole].value = kNone;
  --size_;
}

void VoxelTable::reserve(std::size_t keys) {
  std::size_t capacity = 1024;
  while (capacity < 2 * keys) capacity *= 2;
  if (capacity > slots_.size()) rehash(capacity);
}

void VoxelTable::clear() {
  std::fill(slots_.begin(), slots_.end(), Slot{});
  size_ = 0;
}

void VoxelTable::rehash(std::size_t capacity) {
  std::vector<Slot> old(capacity);
  old.swap(slots_);
  shift_ = 64;
  for (std::size_t c = capacity; c > 1; c /= 2) --shift_;
  size_ = 0;
  for (const Slot& slot : old) {
    if (slot.value != kNone) {
      slots_[probe(slot.key)] = slot;
      ++size_;
    }
  }
}

// ---- VoxelHashMap -----------------------------------------------------------------------------

VoxelHashMap::VoxelHashMap(double voxel_size, int max_points_per_voxel)
    : voxel_size_(voxel_size),
      inverse_voxel_size_(1.0 / voxel_size),
      max_points_(max_points_per_voxel),
      min_spacing_sq_(voxel_size * voxel_size / max_points_per_voxel) {
  if (!(voxel_size > 0.0)) throw Error("VoxelHashMap: voxel size must be positive");
  if (max_points_per_voxel < 1 || max_points_per_voxel > 255)
    throw Error("VoxelHashMap: max points per voxel must be in 1..255");
}

void VoxelHashMap::add_points(const std::vector<Eigen::Vector3d>& points_world) {
  for (const Eigen::Vector3d& p : points_world) {
    const Eigen::Vector3f q = p.cast<float>();
    const Voxel voxel = voxel_of(p, inverse_voxel_size_);
    const auto [b, opened] = table_.emplace(voxel, std::uint32_t(keys_.size()));
    if (opened) {
      keys_.push_back(voxel);
      counts_.push_back(1);
      points_.resize(points_.size() + std::size_t(max_points_));
      points_[std::size_t(b) * std::size_t(max_points_)] = q;
      continue;
    }
    const int count = counts_[b];
    if (count >= max_points_) continue;
    Eigen::Vector3f* pts = points_.data() + std::size_t(b) * std::size_t(max_points_);
    const bool crowded = std::any_of(
        pts, pts + count, [&](const Eigen::Vector3f& m) { return double((m - q).squaredNorm()) < min_spacing_sq_; });
    if (!crowded) {
      pts[count] = q;
      counts_[b] = std::uint8_t(count + 1);
    }
  }
}

void VoxelHashMap::remove_block(std::size_t b) {
  table_.erase(keys_[b]);
  const std::size_t last = keys_.size() - 1;
  if (b != last) {  // move the last block into the gap
    keys_[b] = keys_[last];
    counts_[b] = counts_[last];
    std::copy_n(points_.begin() + std::ptrdiff_t(last * std::size_t(max_points_)), max_points_,
                points_.begin() + std::ptrdiff_t(b * std::size_t(max_points_)));
    table_.assign(keys_[b], std::uint32_t(b));
  }
  keys_.pop_back();
  counts_.pop_back();
  points_.resize(last * std::size_t(max_points_));
}

void VoxelHashMap::remove_far_from(const Eigen::Vector3d& origin, double max_distance) {
  const double max_sq = max_distance * max_distance;
  for (std::size_t b = 0; b < keys_.size();) {
    if ((block(b)[0].cast<double>() - origin).squaredNorm() > max_sq) {
      remove_block(b);  // block b is now the former last one: look at it again
    } else {
      ++b;
    }
  }
}

bool VoxelHashMap::nearest(const Eigen::Vector3d& query, Eigen::Vector3d& nearest, double& distance_sq) const {
  const Eigen::Vector3f q = query.cast<float>();
  float best = std::numeric_limits<float>::infinity();
  const Eigen::Vector3f* best_point = nullptr;
  for_each_point_around(voxel_of(query, inverse_voxel_size_), [&](const Eigen::Vector3f& p) {
    const float d = (p - q).squaredNorm();
    if (d < best) {
      best = d;
      best_point = &p;
    }
  });
  if (!best_point) return false;
  nearest = best_point->cast<double>();
  distance_sq = (nearest - query).squaredNorm();
  return true;
}

std::size_t VoxelHashMap::neighbours(const Eigen::Vector3d& query, double radius,
                                     std::vector<Eigen::Vector3d>& out) const {
  const Eigen::Vector3f q = query.cast<float>();
  const float radius_sq = static_cast<float>(radius * radius);
  const std::size_t before = out.size();
  for_each_point_around(voxel_of(query, inverse_voxel_size_), [&](const Eigen::Vector3f& p) {
    if ((p - q).squaredNorm() <= radius_sq) out.push_back(p.cast<double>());
  });
  return out.size() - before;
}

std::vector<Eigen::Vector3d> VoxelHashMap::point_cloud() const {
  std::vector<Eigen::Vector3d> cloud;
  cloud.reserve(points());
  for (std::size_t b = 0; b < keys_.size(); ++b) {
    for (int i = 0; i < counts_[b]; ++i) cloud.push_back(block(b)[i].cast<double>());
  }
  return cloud;
}

std::size_t VoxelHashMap::points() const {
  std::size_t n = 0;
  for (const std::uint8_t c : counts_) n += c;
  return n;
}

void VoxelHashMap::clear() {
  table_.clear();
  keys_.clear();
  counts_.clear();
  points_.clear();
}

}  // namespace glidr::odometry
