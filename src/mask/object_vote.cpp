#include "mask/object_vote.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "core/error.hpp"
#include "mask/dynamic_mask.hpp"

namespace glidr::mask {
namespace {

/// A voxel's three signed indices packed into 63 bits (21 each, as unsigned: +-1 million voxels).
std::uint64_t voxel_key(int x, int y, int z) {
  constexpr std::uint64_t mask = (std::uint64_t{1} << 21) - 1;
  return ((std::uint64_t(std::uint32_t(x)) & mask) << 42) | ((std::uint64_t(std::uint32_t(y)) & mask) << 21) |
         (std::uint64_t(std::uint32_t(z)) & mask);
}

std::int32_t find(std::vector<std::int32_t>& parent, std::int32_t a) {
  while (parent[a] != a) a = parent[a] = parent[parent[a]];
  return a;
}

}  // namespace

ObjectRule object_rule_from_name(const std::string& name) {
  if (name == "none") return ObjectRule::None;
  if (name == "vote") return ObjectRule::Vote;
  if (name == "shape") return ObjectRule::Shape;
  throw Error("mask objects: '" + name + "' is not one of vote, shape, none");
}

std::string object_rule_name(ObjectRule rule) {
  return rule == ObjectRule::None ? "none" : rule == ObjectRule::Vote ? "vote" : "shape";
}

float object_voxel(float metres, const std::string& what) {
  if (!(std::isfinite(metres) && metres >= 0.05f && metres <= 5.f)) {
    throw Error(what + ": the object voxel must be between 0.05 and 5 metres, not " + std::to_string(metres));
  }
  return metres;
}

std::vector<std::int32_t> object_ids(const Scan& scan, const std::vector<std::uint8_t>& member, float voxel,
                                     std::int32_t& objects) {
  if (member.size() != scan.size()) {
    throw Error("mask objects: " + std::to_string(member.size()) + " flags for " + std::to_string(scan.size()) +
                " points");
  }
  if (!(voxel > 0)) throw Error("mask objects: the voxel must be positive");
  constexpr float kReach = 1e6f;  // voxels; beyond it (about 400 km at 0.4 m) a point is dropped
  std::vector<std::int32_t> voxel_of(scan.size(), -1);
  std::unordered_map<std::uint64_t, std::int32_t> voxels;  // key -> voxel index
  std::vector<Eigen::Vector3i> cells;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const auto& p = scan[i];
    if (!member[i]) continue;
    const Eigen::Vector3f c = Eigen::Vector3f(p.x, p.y, p.z) / voxel;
    if (!c.allFinite() || c.cwiseAbs().maxCoeff() > kReach) continue;
    const Eigen::Vector3i cell(int(std::floor(c.x())), int(std::floor(c.y())), int(std::floor(c.z())));
    const auto [it, inserted] = voxels.try_emplace(voxel_key(cell.x(), cell.y(), cell.z()), std::int32_t(cells.size()));
    if (inserted) cells.push_back(cell);
    voxel_of[i] = it->second;
  }
  std::vector<std::int32_t> parent(cells.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t v = 0; v < cells.size(); ++v) {
    const auto& c = cells[v];
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = voxels.find(voxel_key(c.x() + dx, c.y() + dy, c.z() + dz));
          if (it == voxels.end()) continue;
          const std::int32_t a = find(parent, std::int32_t(v)), b = find(parent, it->second);
          if (a != b) parent[std::max(a, b)] = std::min(a, b);
        }
  }
  std::vector<std::int32_t> ids(scan.size(), -1), object_of_root(cells.size(), -1);
  objects = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (voxel_of[i] < 0) continue;
    auto& object = object_of_root[find(parent, voxel_of[i])];
    if (object < 0) object = objects++;
    ids[i] = object;
  }
  return ids;
}

void vote_objects(const Scan& scan, std::vector<std::uint32_t>& labels, const std::vector<std::uint8_t>& abstain,
                  const ObjectVoteOptions& options) {
  if (labels.size() != scan.size() || (!abstain.empty() && abstain.size() != scan.size())) {
    throw Error("mask objects: " + std::to_string(labels.size()) + " labels and " + std::to_string(abstain.size()) +
                " abstentions for " + std::to_string(scan.size()) + " points");
  }
  if (options.rule == ObjectRule::None) return;
  const auto ground_height = local_ground_heights(scan, options.ground);
  const auto ground = ground_points(scan, ground_height, options.ground);
  std::vector<std::uint8_t> member(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) member[i] = !ground[i];
  std::int32_t objects = 0;
  const auto ids = object_ids(scan, member, options.voxel, objects);
  struct Object {
    std::int64_t dynamic = 0, static_ = 0, points = 0;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    Eigen::Matrix2d outer = Eigen::Matrix2d::Zero();
    float top = -std::numeric_limits<float>::infinity(), ground = std::numeric_limits<float>::infinity();
  };
  std::vector<Object> stats(static_cast<std::size_t>(objects));
  std::vector<std::vector<float>> grounds(stats.size());  // metres: each object's points' local ground heights
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (ids[i] < 0) continue;
    auto& o = stats[std::size_t(ids[i])];
    const bool votes = abstain.empty() || !abstain[i];
    o.dynamic += votes && labels[i] == kDynamicLabel;
    o.static_ += votes && labels[i] == kStaticLabel;
    const Eigen::Vector2d xy(scan[i].x, scan[i].y);
    ++o.points;
    o.sum += xy;
    o.outer += xy * xy.transpose();
    o.top = std::max(o.top, scan[i].z);
    if (std::isfinite(ground_height[i])) grounds[std::size_t(ids[i])].push_back(ground_height[i]);
  }
  // An object's ground is the median of its points' local ground heights, not their lowest: one
  // low cell under a long object does not make the whole of it tall.
  for (std::size_t o = 0; o < stats.size(); ++o) {
    auto& g = grounds[o];
    if (g.empty()) continue;
    std::nth_element(g.begin(), g.begin() + std::ptrdiff_t(g.size() / 2), g.end());
    stats[o].ground = g[g.size() / 2];
  }
  // A candidate: its votes' majority dynamic (any vote, by shape alone); the principal axes of each
  // candidate's footprint, and its extents along them, below.
  const auto candidate = [&](const Object& s) {
    return options.rule == ObjectRule::Shape ? s.dynamic + s.static_ > 0 : s.dynamic > s.static_;
  };
  std::vector<Eigen::Matrix2d> axes(stats.size());
  std::vector<Eigen::Vector2d> low(stats.size(), Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity())),
      high(stats.size(), Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity()));
  for (std::size_t o = 0; o < stats.size(); ++o) {
    if (!candidate(stats[o])) continue;
    const Eigen::Vector2d mean = stats[o].sum / double(stats[o].points);
    const Eigen::Matrix2d covariance = stats[o].outer / double(stats[o].points) - mean * mean.transpose();
    axes[o] = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(covariance).eigenvectors();
  }
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (ids[i] < 0 || !candidate(stats[std::size_t(ids[i])])) continue;
    const std::size_t o = std::size_t(ids[i]);
    const Eigen::Vector2d along = axes[o].transpose() * Eigen::Vector2d(scan[i].x, scan[i].y);
    low[o] = low[o].cwiseMin(along);
    high[o] = high[o].cwiseMax(along);
  }
  std::vector<std::uint32_t> verdict(stats.size(), kUnlabelled);  // kUnlabelled: no votes, each point keeps its label
  for (std::size_t o = 0; o < stats.size(); ++o) {
    const auto& s = stats[o];
    if (s.dynamic + s.static_ == 0) continue;
    const Eigen::Vector2d extent = high[o] - low[o];  // minor axis first (Eigen sorts eigenvalues up)
    const bool vehicle = candidate(s) && extent.x() <= options.max_width && extent.y() <= options.max_length &&
                         s.top - s.ground <= options.max_height &&
                         (options.rule != ObjectRule::Shape || s.top - s.ground >= options.shape_min_height);
    verdict[o] = vehicle ? kDynamicLabel : kStaticLabel;
  }
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (ids[i] < 0 || labels[i] == kUnlabelled) continue;
    const auto v = verdict[std::size_t(ids[i])];
    if (v != kUnlabelled) labels[i] = v;
  }
}

}  // namespace glidr::mask
