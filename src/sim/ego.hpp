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
  Path route;                                  // the path driven (the middle of the ego's lane)
  std::vector<float> arc;                      // the ego's arc length along `route` at each frame, metres
};

struct DriveOptions {
  double frame_period = 0.1;             // 10 Hz
  float cruise_speed = 9.f;              // m/s
  float lateral_accel = 2.f;             // m/s^2: turn speed = sqrt(a / curvature)
  float accel = 1.5f, brake = 2.5f;      // m/s^2
  float stop_spacing = 250.f;            // mean metres between stops
  float lane_offset = -1.8f;             // right-hand traffic: the middle of the lane
  float start = 15.f;                    // metres into the route at the first frame
  float wheelbase = 2.7f, track = 1.6f;  // metres between the axles, and between the wheels of one
};

EgoDrive drive(const Town& town, int frames, float mount_height, std::mt19937_64& rng,
               const DriveOptions& options = {});

/// Traffic that drives with the ego, as in a queue or on a busy multi-lane road: vehicles
/// ahead of and behind it in its lane, and lorries, buses and vans in the lane to its right,
/// each at the ego's speed (stopping when it stops) give or take a slow surge of a metre or two.
/// To odometry they look nearly static: the case a mask of moving objects exists for.
struct EgoTraffic {
  int ahead = 0, behind = 0;  // in the ego's lane
  int alongside = 0;          // in the next lane to the right, `lane_width` over
  float lane_width = 3.5f;    // metres
};

/// Adds `traffic`'s vehicles to `town` as moving agents following `ego` (instances after the
/// town's). Fails where the vehicles do not fit (more than 6 in a lane).
void add_ego_traffic(Town& town, const EgoDrive& ego, const EgoTraffic& traffic, std::mt19937_64& rng);

}  // namespace glidr::sim
