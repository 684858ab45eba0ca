#pragma once
// The simulated spinning LiDAR: beam elevations, column azimuths, noise and dropout.
#include <Eigen/Core>
#include <string>

namespace glidr::sim {

struct LidarModel {
  std::string name = "hdl64";
  int beams = 64;               // rows, beam 0 the highest
  float fov_up_deg = 2.0f;      // elevation of beam 0
  float fov_down_deg = -24.9f;  // elevation of the last beam
  int columns = 1024;           // azimuth steps per revolution
  float max_range = 120.f;      // metres; farther surfaces give no return
  float min_range = 1.0f;       // metres; nearer hits are dropped (the sensor's blind zone)
  float range_noise = 0.02f;    // Gaussian range noise sigma, metres
  float dropout = 0.01f;        // probability that a ray returns nothing
  float mount_height = 1.73f;   // LiDAR above the road (KITTI), metres

  /// Elevation of `beam` (rad): beams spaced evenly from fov_up to fov_down.
  float elevation(int beam) const;
  /// Azimuth of `column` (rad), matching the range-image projection: column c is centred at
  /// pi (1 - 2 (c + 0.5) / columns), so the middle column looks along +x.
  float azimuth(int column) const;
  /// Unit ray direction in the LiDAR frame (x forward, y left, z up).
  Eigen::Vector3f direction(int beam, int column) const;
  /// Throws glidr::Error on impossible parameters (no beams, negative ranges, ...).
  void validate() const;
};

/// "hdl64" (KITTI's HDL-64E: 64 beams, +2 to -24.9 deg) or "vlp16" (16 beams, +-15 deg), 1024
/// columns, or "custom:BEAMS:UP:DOWN:COLUMNS" (e.g. custom:32:10:-30:2048). Throws for others.
LidarModel lidar_model(const std::string& spec);

}  // namespace glidr::sim
