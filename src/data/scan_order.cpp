#include "data/scan_order.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "data/fast_atan2.hpp"

namespace glidr::data {
namespace {

constexpr float kTurn = 360.f, kHalfTurn = 180.f, kLaserSweep = 90.f;  // degrees
constexpr float kCutStep = 0.25f, kCutReach = 45.f;                    // degrees: the cut's search
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// How far into the turn from `cut` (both in [-180 - kCutReach, 180]): [0, 360).
inline float along(float azimuth, float cut) {
  float a = azimuth - cut;  // (-360, 360 + kCutReach]
  a += a < 0.f ? kTurn : 0.f;
  return a >= kTurn ? a - kTurn : a;
}

/// The lasers with the azimuth measured from `cut`; returns their count (0 without an azimuth).
/// `turn`, when not null, gets each point's along().
std::int32_t find_lasers(const std::vector<float>& azimuth, float cut, std::vector<std::int32_t>& rows,
                         std::vector<float>* turn = nullptr) {
  std::int32_t row = -1;
  float previous = 0.f, swept = 0.f;
  for (std::size_t i = 0; i < azimuth.size(); ++i) {
    if (std::isnan(azimuth[i])) continue;
    const float a = along(azimuth[i], cut), step = a - previous;
    if (turn) (*turn)[i] = a;
    if (row < 0) {
      row = 0;
      swept = a;
    } else if (step < -kHalfTurn) {  // past the cut: a new laser, or a step back and forth across it
      if (swept > kLaserSweep) ++row;
      swept = a;
    } else if (step <= kHalfTurn) {  // (a larger step forward is a step back across the cut)
      swept = std::max(swept, a);
    }
    previous = a;
    rows[i] = row;
  }
  return row + 1;
}

/// How far the true cut lies before `cut` (degrees, a multiple of kCutStep): the lasers' last
/// points in each step before `cut` are tested against the next laser's median elevation.
float cut_offset(const Scan& scan, const std::vector<float>& turn, const std::vector<std::int32_t>& rows, int beams) {
  auto elevation = [&](std::size_t i) {
    const auto& p = scan[i];
    return fast_atan2(p.z, std::sqrt(p.x * p.x + p.y * p.y));
  };
  std::vector<std::vector<float>> samples(static_cast<std::size_t>(beams));  // every 16th point: the medians
  for (std::size_t i = 0; i < rows.size(); i += 16)
    if (rows[i] >= 0) samples[std::size_t(rows[i])].push_back(elevation(i));
  std::vector<float> median(std::size_t(beams), kNaN);
  for (std::size_t b = 0; b < samples.size(); ++b) {
    auto& s = samples[b];
    if (s.empty()) continue;
    std::nth_element(s.begin(), s.begin() + std::ptrdiff_t(s.size() / 2), s.end());
    median[b] = s[s.size() / 2];
  }
  constexpr int kSteps = int(kCutReach / kCutStep);
  std::vector<int> nearer_next(kSteps, 0), counted(kSteps, 0);  // step k: [cut - (k + 1) kCutStep, cut - k kCutStep)
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::int32_t b = rows[i];
    if (b < 0 || b + 1 >= beams || std::isnan(median[std::size_t(b)]) || std::isnan(median[std::size_t(b) + 1]))
      continue;
    const float before = kTurn - turn[i];  // (0, 360]: how far before the cut
    if (before >= kCutReach) continue;
    const int k = int(before / kCutStep);
    const float e = elevation(i);
    ++counted[std::size_t(k)];
    nearer_next[std::size_t(k)] += std::fabs(e - median[std::size_t(b) + 1]) < std::fabs(e - median[std::size_t(b)]);
  }
  int k = 0;
  while (k < kSteps && counted[std::size_t(k)] > 0 && 2 * nearer_next[std::size_t(k)] > counted[std::size_t(k)]) ++k;
  return float(k) * kCutStep;
}

}  // namespace

std::vector<std::int32_t> scan_order_rows(const Scan& scan, int beams) {
  constexpr float kDegrees = float(180.0 / 3.14159265358979323846);
  const std::size_t n = scan.size();
  std::vector<float> azimuth(n);  // degrees; NaN without one (vectorisable)
  for (std::size_t i = 0; i < n; ++i) {
    const float x = scan[i].x, y = scan[i].y, z = scan[i].z;
    const bool has =
        std::fabs(x) + std::fabs(y) + std::fabs(z) <= std::numeric_limits<float>::max() && (x != 0.f || y != 0.f);
    azimuth[i] = has ? fast_atan2(y, x) * kDegrees : kNaN;
  }
  const auto first = std::find_if(azimuth.begin(), azimuth.end(), [](float a) { return !std::isnan(a); });
  std::vector<std::int32_t> rows(n, -1);
  if (first == azimuth.end()) return rows;
  std::vector<float> turn(n);
  const std::int32_t lasers = find_lasers(azimuth, *first, rows, &turn);
  if (lasers != beams) {
    throw ScanOrderError(
        "the scan's point order gives " + std::to_string(lasers) + " laser" + (lasers == 1 ? "" : "s") + ", not " +
        std::to_string(beams) +
        ": not a raw scan stored laser by laser, counter-clockwise, as KITTI's (project it by elevation)");
  }
  if (const float offset = cut_offset(scan, turn, rows, beams); offset > 0.f) {
    std::vector<std::int32_t> moved(n, -1);
    if (find_lasers(azimuth, *first - offset, moved) == beams) rows = std::move(moved);
  }
  return rows;
}

}  // namespace glidr::data
