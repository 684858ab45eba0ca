#include "sim/ego.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/math.hpp"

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
  float s = std::min(options.start, route.length()), v = 0.5f * options.cruise_speed,
        waiting = 0.f;  // start between intersections
  std::size_t next_stop = 0;
  const int substeps = 10;
  const float dt = float(options.frame_period) / substeps;
  for (int frame = 0; frame < frames; ++frame) {
    const Eigen::Vector2f p = route.point_at(s);
    const float yaw = route.heading_at(s);
    out.T_world_lidar.push_back(on_the_ground(town, p, yaw, mount_height, options));
    out.arc.push_back(s);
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
  out.route = route;
  return out;
}

void add_ego_traffic(Town& town, const EgoDrive& ego, const EgoTraffic& traffic, std::mt19937_64& rng) {
  for (int count : {traffic.ahead, traffic.behind, traffic.alongside})
    if (count < 0 || count > 6)
      throw Error("simulate: " + std::to_string(count) + " vehicles in a lane beside the ego (0 to 6 fit)");
  if (traffic.ahead + traffic.behind + traffic.alongside == 0) return;  // draws nothing: other towns unchanged
  std::uint16_t next_instance = 1;
  for (const Agent& a : town.agents) next_instance = std::max<std::uint16_t>(next_instance, a.instance + 1);
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  const auto between = [&](float lo, float hi) { return lo + (hi - lo) * unit(rng); };
  const float pi = float(kPi);
  // A slow surge about a place beside the ego: `amplitude` metres, `period` seconds.
  struct Surge {
    float amplitude, period, phase;
  };
  const auto surge = [&](float amplitude_lo, float amplitude_hi, float period_lo, float period_hi) {
    const float amplitude = between(amplitude_lo, amplitude_hi), period = between(period_lo, period_hi);
    return Surge{amplitude, period, between(0.f, 2 * pi)};
  };
  // One vehicle `gap` metres ahead of the ego (negative: behind), `lateral` to its left.
  const auto follow = [&](AgentKind kind, float gap, float lateral, const Surge& wave) {
    Agent agent;
    agent.kind = kind;
    agent.moving = true;
    agent.instance = next_instance++;
    agent.route = ego.route;
    agent.lateral = lateral;
    agent.frame_period = ego.times.size() > 1 ? ego.times[1] - ego.times[0] : 0.1;
    for (std::size_t f = 0; f < ego.arc.size(); ++f) {
      const float t = float(f * agent.frame_period);
      const float s =
          ego.arc[f] + gap + wave.amplitude * (std::sin(2 * pi * t / wave.period + wave.phase) - std::sin(wave.phase));
      agent.arc_at_frame.push_back(std::clamp(s, 0.f, ego.route.length()));
    }
    town.agents.push_back(std::move(agent));
  };
  // In the ego's lane, a queue: a car or van every 7.5-10 m (centre to centre) ahead and behind,
  // each surging by its own half metre to a metre and a half.
  for (const float direction : {1.f, -1.f}) {
    float gap = 0;
    for (int k = 0; k < (direction > 0 ? traffic.ahead : traffic.behind); ++k) {
      const AgentKind kind = unit(rng) < 0.7f ? AgentKind::Car : AgentKind::Van;  // draws in a fixed order
      gap += direction * between(7.5f, 10.f);
      follow(kind, gap, 0, surge(0.5f, 1.5f, 8.f, 20.f));
    }
  }
  // In the lane to the right, a platoon of lorries, buses and vans 13-17 m apart, the first beside
  // the ego, the others alternately ahead and behind, which overtakes the ego and falls back
  // (a surge of 6-12 m over 30-60 s).
  const Surge platoon = traffic.alongside > 0 ? surge(6.f, 12.f, 30.f, 60.f) : Surge{0, 1, 0};
  float front = between(-4.f, 4.f), back = front;
  for (int k = 0; k < traffic.alongside; ++k) {
    const float draw = unit(rng);
    const AgentKind kind = draw < 0.4f ? AgentKind::Truck : draw < 0.7f ? AgentKind::Bus : AgentKind::Van;
    const float spacing = between(13.f, 17.f);
    const float at = k == 0 ? front : k % 2 ? (front += spacing) : (back -= spacing);
    follow(kind, at, -traffic.lane_width, platoon);
  }
}

}  // namespace glidr::sim
