#include "pairs/pairs.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "core/error.hpp"
#include "core/math.hpp"
#include "data/scan_order.hpp"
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

/// Pixel and range of a point in the occlusion image, -1 when outside it. The row is the point's
/// laser where the sensor's rows come from the scan order (`laser`, carried from the original
/// scan: a moved point keeps the laser that measured it), else its elevation's.
struct Pixel {
  int row = -1, col = -1;
  float range = 0;
};
Pixel pixel_of(const PointXYZI& p, const PairOptions& o, std::int32_t laser) {
  const float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
  if (!(r > 0)) return {};
  int row = laser;
  if (!o.sensor.rows_from_scan_order) {
    const float down = float(o.sensor.fov_down_deg * kPi / 180),
                fov = float((o.sensor.fov_up_deg - o.sensor.fov_down_deg) * kPi / 180);
    const float v = data::row_fraction_by_elevation(p.z, r, down, fov) * float(o.sensor.beams);
    row = v >= 0 && v < float(o.sensor.beams) ? int(v) : -1;
  }
  if (row < 0 || row >= o.sensor.beams) return {};
  const float u = data::column_fraction(p.x, p.y) * float(o.occlusion_width);
  return {row, std::clamp(int(u), 0, o.occlusion_width - 1), r};
}

/// Nearest range per pixel of `points` (infinity where none), [beams * width]; `lasers` one per
/// point (-1 where the rows are by elevation).
std::vector<float> nearest_range(const Scan& points, const std::vector<std::int32_t>& lasers, const PairOptions& o,
                                 int spread) {
  std::vector<float> image(std::size_t(o.sensor.beams) * std::size_t(o.occlusion_width),
                           std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const Pixel px = pixel_of(p, o, lasers[i]);
    if (px.row < 0) continue;
    for (int dc = -spread; dc <= spread; ++dc) {
      const int col = (px.col + dc + o.occlusion_width) % o.occlusion_width;
      float& cell = image[std::size_t(px.row) * std::size_t(o.occlusion_width) + std::size_t(col)];
      cell = std::min(cell, px.range);
    }
  }
  return image;
}

/// Points of the objects of `source`, rotated into `target`, with their labels and lasers.
struct Moved {
  Scan points;
  std::vector<std::uint32_t> labels;
  std::vector<std::int32_t> lasers;
  int objects = 0;
};
Moved moved_objects(const Scan& scan, const std::vector<std::uint32_t>& labels, const std::vector<std::int32_t>& lasers,
                    const std::map<std::uint32_t, Object>& objects, const SectorChoice& choice, const PairOptions& o) {
  const float angle = rotation_between(choice.source, choice.target, o.sectors);
  Moved moved;
  for (const auto& [label, object] : objects) {
    if (sector_of(object.cx, object.cy, o.sectors) != choice.source) continue;
    ++moved.objects;
    for (std::size_t i : object.points) {
      moved.points.push_back(rotate(scan[i], angle));
      moved.labels.push_back(labels[i]);
      moved.lasers.push_back(lasers[i]);
    }
  }
  return moved;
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
  std::vector<std::int32_t> lasers;  // each scan point's (scan_order_rows), or -1: rows by elevation
  std::map<std::uint32_t, Object> objects;
  Scan static_points;
  std::vector<std::uint32_t> static_labels;
  std::vector<std::int32_t> static_lasers;
  std::vector<int> objects_in, road_in;
};

Analysis analyse(const Scan& scan, const std::vector<std::uint32_t>& labels, const PairOptions& o) {
  if (labels.size() != scan.size()) throw Error("pairs: label count does not match the scan");
  Analysis a;
  a.lasers = o.sensor.rows_from_scan_order ? data::scan_order_rows(scan, o.sensor.beams)
                                           : std::vector<std::int32_t>(scan.size(), -1);
  a.objects = movable_objects(scan, labels);
  a.objects_in.assign(std::size_t(o.sectors), 0);
  a.road_in.assign(std::size_t(o.sectors), 0);
  for (const auto& [label, object] : a.objects) ++a.objects_in[std::size_t(sector_of(object.cx, object.cy, o.sectors))];
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!finite(scan[i]) || data::is_movable(data::semantic_id(labels[i]))) continue;
    a.static_points.push_back(scan[i]);
    a.static_labels.push_back(labels[i]);
    a.static_lasers.push_back(a.lasers[i]);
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
  std::vector<std::int32_t> near_lasers;
  for (std::size_t i = 0; i < a.static_points.size(); ++i) {
    const auto& p = a.static_points[i];
    if (!near_candidate[std::size_t(sector_of(p.x, p.y, o.sectors))]) continue;
    near_points.push_back(p);
    near_lasers.push_back(a.static_lasers[i]);
  }
  const auto surface = nearest_range(near_points, near_lasers, o, 0);
  for (int target : candidates) {
    const Moved moved = moved_objects(scan, labels, a.lasers, a.objects, {choice.source, target}, o);
    std::size_t blocked = 0, seen = 0;
    for (std::size_t i = 0; i < moved.points.size(); ++i) {
      const Pixel px = pixel_of(moved.points[i], o, moved.lasers[i]);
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
  const Moved moved = moved_objects(scan, labels, a.lasers, a.objects, *choice, o);
  frame.objects_moved = moved.objects;
  frame.points_moved = moved.points.size();
  // Occlusion: a static point behind an inserted point's pixel (or a neighbouring column) is
  // hidden from the sensor. Only the target sector and its neighbours can hold such points.
  const auto occluder = nearest_range(moved.points, moved.lasers, o, o.occlusion_spread);
  std::vector<char> kept(frame.static_points.size(), 1);
  for (std::size_t i = 0; i < frame.static_points.size(); ++i) {
    const auto& p = frame.static_points[i];
    const int sector = sector_of(p.x, p.y, o.sectors);
    const int distance =
        std::min((sector - choice->target + o.sectors) % o.sectors, (choice->target - sector + o.sectors) % o.sectors);
    if (distance > 1) continue;
    const Pixel px = pixel_of(p, o, a.static_lasers[i]);
    if (px.row >= 0 &&
        occluder[std::size_t(px.row) * std::size_t(o.occlusion_width) + std::size_t(px.col)] < px.range) {
      ++frame.points_occluded;
      kept[i] = 0;
    }
  }
  frame.dynamic_points.reserve(frame.static_points.size() + moved.points.size());
  const auto emit_static = [&](std::size_t i) {
    frame.dynamic_points.push_back(frame.static_points[i]);
    frame.dynamic_labels.push_back(frame.static_labels[i]);
  };
  const auto emit_moved = [&](std::size_t m) {
    frame.dynamic_points.push_back(moved.points[m]);
    frame.dynamic_labels.push_back(moved.labels[m]);
  };
  if (!o.sensor.rows_from_scan_order) {  // the static points, then the moved ones
    for (std::size_t i = 0; i < kept.size(); ++i)
      if (kept[i]) emit_static(i);
    for (std::size_t m = 0; m < moved.points.size(); ++m) emit_moved(m);
    return frame;
  }
  // Rows from the scan order: each moved point joins its laser's run where its azimuth falls, so
  // that the dynamic copy is stored laser by laser as the scan was (and its lasers are found
  // again). Azimuths are measured from each run's first point, a few degrees of jitter before it
  // counting as the start.
  const int beams = o.sensor.beams;
  std::vector<double> run_start(std::size_t(beams), std::nan(""));
  for (std::size_t i = 0; i < frame.static_points.size(); ++i) {
    const std::int32_t b = a.static_lasers[i];
    if (b >= 0 && std::isnan(run_start[std::size_t(b)]))
      run_start[std::size_t(b)] = data::azimuth(frame.static_points[i].x, frame.static_points[i].y);
  }
  const auto along_run = [&](const PointXYZI& p, std::int32_t b) {
    const double start = std::isnan(run_start[std::size_t(b)]) ? -kPi : run_start[std::size_t(b)];
    double d = data::azimuth(p.x, p.y) - start;  // counter-clockwise from the run's start
    while (d < -kPi / 8) d += 2 * kPi;
    while (d >= 2 * kPi - kPi / 8) d -= 2 * kPi;
    return d;
  };
  std::vector<std::vector<std::size_t>> waiting(
      static_cast<std::size_t>(beams));  // moved points by laser, along the run
  for (std::size_t m = 0; m < moved.points.size(); ++m)
    if (moved.lasers[m] >= 0) waiting[std::size_t(moved.lasers[m])].push_back(m);
  for (std::int32_t b = 0; b < beams; ++b) {
    auto& q = waiting[std::size_t(b)];
    std::stable_sort(q.begin(), q.end(), [&](std::size_t x, std::size_t y) {
      return along_run(moved.points[x], b) < along_run(moved.points[y], b);
    });
  }
  std::vector<std::size_t> next(std::size_t(beams), std::size_t(0));
  std::int32_t laser = 0;                                        // the run being written
  const auto flush_until = [&](std::int32_t b, double before) {  // moved points of runs < b, and of b before `before`
    for (; laser < b; ++laser)
      for (auto& n = next[std::size_t(laser)]; n < waiting[std::size_t(laser)].size(); ++n)
        emit_moved(waiting[std::size_t(laser)][n]);
    if (b >= beams) return;
    auto& q = waiting[std::size_t(b)];
    for (auto& n = next[std::size_t(b)]; n < q.size() && along_run(moved.points[q[n]], b) < before; ++n)
      emit_moved(q[n]);
  };
  for (std::size_t i = 0; i < frame.static_points.size(); ++i) {
    const std::int32_t b = a.static_lasers[i];
    if (b >= laser) flush_until(b, along_run(frame.static_points[i], b));
    if (kept[i]) emit_static(i);
  }
  flush_until(beams, 0);
  for (std::size_t m = 0; m < moved.points.size(); ++m)  // a moved point without a laser (no azimuth)
    if (moved.lasers[m] < 0) emit_moved(m);
  return frame;
}

}  // namespace glidr::pairs
