#pragma once
// The ego vehicle: drives a random route through the town at 10 Hz, slowing for turns and
// stopping now and then, and carries the LiDAR. Its body rests on the ground under its four
// wheels, so that it pitches, rolls and heaves with the road (T_world_lidar is a full 6-DoF pose).
#include <Eigen/Core>
#include <random>
#include <vector>

#include "sim/town.hpp"

namespace glidr::sim {

struct EgoDrive {
  std::vector<Eigen::Matrix4d> T_world_lidar;  // one per frame
  std::vector<double> times;                   // seconds from the first frame
  std::vector<float> speeds;                   // m/s
};

struct DriveOptions {
  double frame_period = 0.1;             // 10 Hz
  float cruise_speed = 9.f;              // m/s
  float lateral_accel = 2.f;             // m/s^2: turn speed = sqrt(a / curvature)
  float accel = 1.5f, brake = 2.5f;      // m/s^2
  float stop_spacing = 250.f;            // mean metres between stops
  float lane_offset = -1.8f;             // right-hand traffic: the middle of the lane
  float wheelbase = 2.7f, track = 1.6f;  // metres between the axles, and between the wheels of one
};

EgoDrive drive(const Town& town, int frames, float mount_height, std::mt19937_64& rng,
               const DriveOptions& options = {});

}  // namespace glidr::sim
