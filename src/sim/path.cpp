#include "sim/path.hpp"

#include <algorithm>
#include <cmath>

namespace glidr::sim {

Path::Path(std::vector<Eigen::Vector2f> points) : points_(std::move(points)) {
  // Drop repeated points so that every segment has a direction.
  points_.erase(std::unique(points_.begin(), points_.end(),
                            [](const Eigen::Vector2f& a, const Eigen::Vector2f& b) { return (a - b).norm() < 1e-4f; }),
                points_.end());
  arc_.resize(points_.size(), 0.f);
  for (std::size_t i = 1; i < points_.size(); ++i) arc_[i] = arc_[i - 1] + (points_[i] - points_[i - 1]).norm();
}

std::size_t Path::segment_at(float s) const {
  const auto it = std::upper_bound(arc_.begin(), arc_.end(), s);
  const std::size_t i = std::size_t(std::max<std::ptrdiff_t>(1, it - arc_.begin()));
  return std::min(i, points_.size() - 1) - 1;
}

Eigen::Vector2f Path::point_at(float s) const {
  if (points_.size() < 2) return points_.empty() ? Eigen::Vector2f::Zero() : points_[0];
  s = std::clamp(s, 0.f, length());
  const std::size_t i = segment_at(s);
  const float span = arc_[i + 1] - arc_[i];
  const float f = span > 0 ? (s - arc_[i]) / span : 0.f;
  return points_[i] + f * (points_[i + 1] - points_[i]);
}

float Path::heading_at(float s) const {
  if (points_.size() < 2) return 0.f;
  // The chord over +-1 m, not the segment's direction: a vehicle's heading turns continuously, and
  // a segment's would hold for a metre and then jump (8 deg between two frames of a turn).
  constexpr float kHalfChord = 1.f;
  s = std::clamp(s, 0.f, length());
  const Eigen::Vector2f d = point_at(std::min(length(), s + kHalfChord)) - point_at(std::max(0.f, s - kHalfChord));
  if (d.norm() > 1e-4f) return std::atan2(d.y(), d.x());
  const std::size_t i = segment_at(s);
  const Eigen::Vector2f segment = points_[i + 1] - points_[i];
  return std::atan2(segment.y(), segment.x());
}

float Path::curvature_at(float s, float window) const {
  const float a = heading_at(s - window), b = heading_at(s + window);
  float turn = std::remainder(b - a, 2.f * float(M_PI));
  const float span = std::min(s + window, length()) - std::max(s - window, 0.f);
  return span > 0 ? std::fabs(turn) / span : 0.f;
}

Path Path::smoothed(float step, float radius) const {
  if (points_.size() < 2) return *this;
  std::vector<Eigen::Vector2f> samples;
  for (float s = 0; s < length(); s += step) samples.push_back(point_at(s));
  samples.push_back(point_at(length()));
  const int half = std::max(1, int(std::lround(radius / step)));
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<Eigen::Vector2f> averaged(samples.size());
    for (int i = 0; i < int(samples.size()); ++i) {
      // A window that shrinks near the ends keeps the end points fixed.
      const int w = std::min({half, i, int(samples.size()) - 1 - i});
      Eigen::Vector2f sum = Eigen::Vector2f::Zero();
      for (int k = -w; k <= w; ++k) sum += samples[std::size_t(i + k)];
      averaged[std::size_t(i)] = sum / float(2 * w + 1);
    }
    samples.swap(averaged);
  }
  return Path(std::move(samples));
}

Path Path::offset(float offset) const {
  std::vector<Eigen::Vector2f> shifted;
  shifted.reserve(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Eigen::Vector2f prev = points_[i > 0 ? i - 1 : i], next = points_[i + 1 < points_.size() ? i + 1 : i];
    Eigen::Vector2f d = next - prev;
    if (d.norm() < 1e-6f) d = Eigen::Vector2f::UnitX();
    d.normalize();
    shifted.push_back(points_[i] + offset * Eigen::Vector2f(-d.y(), d.x()));
  }
  return Path(std::move(shifted));
}

}  // namespace glidr::sim
