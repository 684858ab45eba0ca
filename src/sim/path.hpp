#pragma once
// Polylines parameterised by arc length: roads, lanes and the routes that agents follow.
#include <Eigen/Core>
#include <vector>

namespace glidr::sim {

class Path {
 public:
  Path() = default;
  explicit Path(std::vector<Eigen::Vector2f> points);

  float length() const { return arc_.empty() ? 0.f : arc_.back(); }
  const std::vector<Eigen::Vector2f>& points() const { return points_; }
  /// Position at arc length s (clamped to [0, length]).
  Eigen::Vector2f point_at(float s) const;
  /// Heading (rad, from +x) at arc length s: the direction of the chord from s - 1 m to s + 1 m,
  /// continuous in s.
  float heading_at(float s) const;
  /// Unsigned curvature (1/m) estimated over +-`window` metres around s.
  float curvature_at(float s, float window = 4.f) const;

  /// Resampled every `step` metres, then smoothed by a moving average over +-`radius` metres
  /// (twice): turns at intersections become arcs a vehicle can drive.
  Path smoothed(float step, float radius) const;
  /// Shifted by `offset` metres to the left of the direction of travel (negative: right).
  Path offset(float offset) const;

 private:
  std::size_t segment_at(float s) const;
  std::vector<Eigen::Vector2f> points_;
  std::vector<float> arc_;  // cumulative length at each point
};

}  // namespace glidr::sim
