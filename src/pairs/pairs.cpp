#include "pairs/pairs.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "core/error.hpp"
#include "core/math.hpp"
#include "data/semantic_kitti.hpp"

namespace glidr::pairs {
namespace {

namespace sk = data::semantic;

bool finite(const PointXYZI& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

bool is_road(std::uint16_t semantic) {
  return semantic == sk::kRoad || semantic == sk::kParking || semantic == sk::kLaneMarking;
}

/// The movable objects of a scan: point indices by full label (class and instance).
struct Object {
  std::vector<std::size_t> points;
  float cx = 0, cy = 0;  // centroid (x, y)
};
std::map<std::uint32_t, Object> movable_objects(const Scan& scan, const std::vector<std::uint32_t>& labels) {
  std::map<std::uint32_t, Object> objects;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!finite(scan[i]) || !data::is_movable(data::semantic_id(labels[i]))) continue;
    Object& o = objects[labels[i]];
    o.points.push_back(i);
    o.cx += scan[i].x;
    o.cy += scan[i].y;
  }
  for (auto& [label, o] : objects) {
    o.cx /= float(o.points.size());
    o.cy /= float(o.points.size());
  }
  return objects;
}

PointXYZI rotate(const PointXYZI& p, float angle) {
  const float c = std::cos(angle), s = std::sin(angle);
  return {c * p.x - s * p.y, s * p.x + c * p.y, p.z, p.intensity};
}

float rotation_between(int source, int target, int sectors) { return float(2 * kPi * (target - source) / sectors); }

/// Pixel and range of a point in the occlusion image, -1 when outside it.
struct Pixel {
  int row = -1, col = -1;
  float range = 0;
};
Pixel pixel_of(const PointXYZI& p, const PairOptions& o) {
  const float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
  if (!(r > 0)) return {};
  const float down = float(o.sensor.fov_down_deg * kPi / 180),
              fov = float((o.sensor.fov_up_deg - o.sensor.fov_down_deg) * kPi / 180);
  const float v = data::row_fraction_by_elevation(p.z, r, down, fov) * float(o.sensor.beams);
  if (!(v >= 0 && v < float(o.sensor.beams))) return {};
  const float u = data::column_fraction(p.x, p.y) * float(o.occlusion_width);
  return {int(v), std::clamp(int(u), 0, o.occlusion_width - 1), r};
}

/// Nearest range per pixel of `points` (infinity where none), [beams * width].
std::vector<float> nearest_range(const Scan& points, const PairOptions& o, int spread) {
  std::vector<float> image(std::size_t(o.sensor.beams) * std::size_t(o.occlusion_width),
                           std::numeric_limits<float>::infinity());
  for (const auto& p : points) {
    const Pixel px = pixel_of(p, o);
    if (px.row < 0) continue;
    for (int dc = -spread; dc <= spread; ++dc) {
      const int col = (px.col + dc + o.occlusion_width) % o.occlusion_width;
      float& cell = image[std::size_t(px.row) * std::size_t(o.occlusion_width) + std::size_t(col)];
      cell = std::min(cell, px.range);
    }
  }
  return image;
}

/// Points of the objects of `source`, rotated into `target`, with their labels.
void moved_objects(const Scan& scan, const std::vector<std::uint32_t>& labels,
                   const std::map<std::uint32_t, Object>& objects, const SectorChoice& choice, const PairOptions& o,
                   Scan& points, std::vector<std::uint32_t>& point_labels, int& count) {
  const float angle = rotation_between(choice.source, choice.target, o.sectors);
  count = 0;
  for (const auto& [label, object] : objects) {
    if (sector_of(object.cx, object.cy, o.sectors) != choice.source) continue;
    ++count;
    for (std::size_t i : object.points) {
      points.push_back(rotate(scan[i], angle));
      point_labels.push_back(labels[i]);
    }
  }
}

}  // namespace

int sector_of(float x, float y, int sectors) {
  const float a = data::azimuth(x, y) + float(kPi);  // [0, 2 pi]
  return std::min(sectors - 1, int(a * float(sectors) / float(2 * kPi)));
}

namespace {

/// What both the choice and the pair need, computed once: the objects, the static copy and the
/// per-sector counts.
struct Analysis {
  std::map<std::uint32_t, Object> objects;
  Scan static_points;
  std::vector<std::uint32_t> static_labels;
  std::vector<int> objects_in, road_in;
};

Analysis analyse(const Scan& scan, const std::vector<std::uint32_t>& labels, const PairOptions& o) {
  if (labels.size() != scan.size()) throw Error("pairs: label count does not match the scan");
  Analysis a;
  a.objects = movable_objects(scan, labels);
  a.objects_in.assign(std::size_t(o.sectors), 0);
  a.road_in.assign(std::size_t(o.sectors), 0);
  for (const auto& [label, object] : a.objects) ++a.objects_in[std::size_t(sector_of(object.cx, object.cy, o.sectors))];
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!finite(scan[i]) || data::is_movable(data::semantic_id(labels[i]))) continue;
    a.static_points.push_back(scan[i]);
    a.static_labels.push_back(labels[i]);
    if (is_road(data::semantic_id(labels[i]))) ++a.road_in[std::size_t(sector_of(scan[i].x, scan[i].y, o.sectors))];
  }
  return a;
}

std::optional<SectorChoice> choose(const Analysis& a, const Scan& scan, const std::vector<std::uint32_t>& labels,
                                   const PairOptions& o, std::uint64_t seed) {
  if (a.objects.empty()) return std::nullopt;
  SectorChoice choice;
  choice.source = int(std::max_element(a.objects_in.begin(), a.objects_in.end()) - a.objects_in.begin());
  std::vector<int> candidates, valid;
  std::vector<char> near_candidate(std::size_t(o.sectors), 0);
  for (int target = 0; target < o.sectors; ++target) {
    if (a.objects_in[std::size_t(target)] > 0 || a.road_in[std::size_t(target)] < o.min_road_points) continue;
    candidates.push_back(target);
    for (int d = -1; d <= 1; ++d) near_candidate[std::size_t((target + d + o.sectors) % o.sectors)] = 1;
  }
  // The static surface, only where a moved object may land.
  Scan near_points;
  for (const auto& p : a.static_points)
    if (near_candidate[std::size_t(sector_of(p.x, p.y, o.sectors))]) near_points.push_back(p);
  const auto surface = nearest_range(near_points, o, 0);
  for (int target : candidates) {
    Scan moved;
    std::vector<std::uint32_t> moved_labels;
    int count = 0;
    moved_objects(scan, labels, a.objects, {choice.source, target}, o, moved, moved_labels, count);
    std::size_t blocked = 0, seen = 0;
    for (const auto& p : moved) {
      const Pixel px = pixel_of(p, o);
      if (px.row < 0) continue;
      ++seen;
      blocked += surface[std::size_t(px.row) * std::size_t(o.occlusion_width) + std::size_t(px.col)] < px.range - 0.5f;
    }
    if (seen == 0 || double(blocked) > 0.2 * double(seen)) continue;
    valid.push_back(target);
  }
  if (valid.empty()) return std::nullopt;
  std::mt19937_64 rng(seed);
  choice.target = valid[std::uniform_int_distribution<std::size_t>(0, valid.size() - 1)(rng)];
  return choice;
}

}  // namespace

std::optional<SectorChoice> choose_sectors(const Scan& scan, const std::vector<std::uint32_t>& labels,
                                           const PairOptions& o, std::uint64_t seed) {
  return choose(analyse(scan, labels, o), scan, labels, o, seed);
}

PairFrame make_pair(const Scan& scan, const std::vector<std::uint32_t>& labels, const PairOptions& o,
                    const std::optional<SectorChoice>& given, std::uint64_t seed) {
  Analysis a = analyse(scan, labels, o);
  PairFrame frame;
  frame.movable_objects = int(a.objects.size());
  const std::optional<SectorChoice> choice = given ? given : choose(a, scan, labels, o, seed);
  frame.static_points = std::move(a.static_points);
  frame.static_labels = std::move(a.static_labels);
  if (!choice || choice->target < 0) {
    frame.dynamic_points = frame.static_points;
    frame.dynamic_labels = frame.static_labels;
    return frame;
  }
  frame.choice = *choice;
  Scan moved;
  std::vector<std::uint32_t> moved_labels;
  moved_objects(scan, labels, a.objects, *choice, o, moved, moved_labels, frame.objects_moved);
  frame.points_moved = moved.size();
  // Occlusion: a static point behind an inserted point's pixel (or a neighbouring column) is
  // hidden from the sensor. Only the target sector and its neighbours can hold such points.
  const auto occluder = nearest_range(moved, o, o.occlusion_spread);
  frame.dynamic_points.reserve(frame.static_points.size() + moved.size());
  for (std::size_t i = 0; i < frame.static_points.size(); ++i) {
    const auto& p = frame.static_points[i];
    const int sector = sector_of(p.x, p.y, o.sectors);
    const int distance =
        std::min((sector - choice->target + o.sectors) % o.sectors, (choice->target - sector + o.sectors) % o.sectors);
    if (distance <= 1) {
      const Pixel px = pixel_of(p, o);
      if (px.row >= 0 &&
          occluder[std::size_t(px.row) * std::size_t(o.occlusion_width) + std::size_t(px.col)] < px.range) {
        ++frame.points_occluded;
        continue;
      }
    }
    frame.dynamic_points.push_back(p);
    frame.dynamic_labels.push_back(frame.static_labels[i]);
  }
  frame.dynamic_points.insert(frame.dynamic_points.end(), moved.begin(), moved.end());
  frame.dynamic_labels.insert(frame.dynamic_labels.end(), moved_labels.begin(), moved_labels.end());
  return frame;
}

}  // namespace glidr::pairs
