#include "sim/ego.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace glidr::sim {
namespace {

/// T_world_lidar of a vehicle at p heading `yaw` whose body rests on the ground under its four
/// wheels (the plane through the axles' and the sides' mean heights), the LiDAR `mount_height`
/// above the body's centre along its up axis.
Eigen::Matrix4d on_the_ground(const Town& town, const Eigen::Vector2f& p, float yaw, float mount_height,
                              const DriveOptions& o) {
  const Eigen::Vector2f forward(std::cos(yaw), std::sin(yaw)), left(-std::sin(yaw), std::cos(yaw));
  // A wheel's height: the ground's mean over its contact and 0.75 m around it, as tyres and
  // suspension smooth the bumps shorter than the wheel's reach from the body.
  const auto wheel = [&](float along, float across) {
    const Eigen::Vector2f at = p + 0.5f * o.wheelbase * along * forward + 0.5f * o.track * across * left;
    double sum = town.ground_height(at);
    for (const Eigen::Vector2f& d : {forward, Eigen::Vector2f(-forward), left, Eigen::Vector2f(-left)})
      sum += town.ground_height(at + 0.75f * d);
    return sum / 5.0;
  };
  const double front_left = wheel(1, 1), front_right = wheel(1, -1), rear_left = wheel(-1, 1),
               rear_right = wheel(-1, -1);
  const double pitch_slope = 0.5 * (front_left + front_right - rear_left - rear_right) / o.wheelbase;
  const double roll_slope = 0.5 * (front_left + rear_left - front_right - rear_right) / o.track;
  const Eigen::Vector3d x_axis = Eigen::Vector3d(forward.x(), forward.y(), pitch_slope).normalized();
  const Eigen::Vector3d z_axis = x_axis.cross(Eigen::Vector3d(left.x(), left.y(), roll_slope)).normalized();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 1>(0, 0) = x_axis;
  T.block<3, 1>(0, 1) = z_axis.cross(x_axis);
  T.block<3, 1>(0, 2) = z_axis;
  const double centre = 0.25 * (front_left + front_right + rear_left + rear_right);
  T.block<3, 1>(0, 3) = Eigen::Vector3d(p.x(), p.y(), centre) + double(mount_height) * z_axis;
  return T;
}

}  // namespace

EgoDrive drive(const Town& town, int frames, float mount_height, std::mt19937_64& rng, const DriveOptions& options) {
  const float needed = float(frames * options.frame_period) * options.cruise_speed * 1.2f + 100.f;
  const Path route = town.random_route(rng, needed).offset(options.lane_offset);
  // Stops: spaced exponentially along the route, each a 2-4 s wait.
  std::vector<float> stops;
  std::exponential_distribution<float> gap(1.f / options.stop_spacing);
  for (float s = 60.f + gap(rng); s < route.length(); s += 40.f + gap(rng)) stops.push_back(s);
  std::uniform_real_distribution<float> wait_time(2.f, 4.f);

  EgoDrive out;
  float s = std::min(15.f, route.length()), v = 0.5f * options.cruise_speed,
        waiting = 0.f;  // start between intersections
  std::size_t next_stop = 0;
  const int substeps = 10;
  const float dt = float(options.frame_period) / substeps;
  for (int frame = 0; frame < frames; ++frame) {
    const Eigen::Vector2f p = route.point_at(s);
    const float yaw = route.heading_at(s);
    out.T_world_lidar.push_back(on_the_ground(town, p, yaw, mount_height, options));
    out.times.push_back(frame * options.frame_period);
    out.speeds.push_back(v);
    for (int k = 0; k < substeps; ++k) {
      if (waiting > 0) {
        waiting -= dt;
        continue;
      }
      float target = options.cruise_speed;
      // Look ahead for the tightest turn within braking distance.
      for (float ahead = 0; ahead < 40.f; ahead += 4.f) {
        const float curvature = route.curvature_at(s + ahead);
        const float turn_speed = std::sqrt(options.lateral_accel / std::max(curvature, 1e-4f));
        target = std::min(target, std::sqrt(turn_speed * turn_speed + 2.f * options.brake * ahead));
      }
      if (next_stop < stops.size()) {
        const float to_stop = stops[next_stop] - s;
        target = std::min(target, std::sqrt(2.f * options.brake * std::max(0.f, to_stop - 0.5f)));
        if (to_stop < 0.6f && v < 0.5f) {
          v = 0.f;
          waiting = wait_time(rng);
          ++next_stop;
          continue;
        }
      }
      v = target > v ? std::min(target, v + options.accel * dt) : std::max(target, v - options.brake * 1.6f * dt);
      s = std::min(route.length(), s + v * dt);
    }
  }
  return out;
}

}  // namespace glidr::sim
