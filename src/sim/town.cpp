#include "sim/town.hpp"

#include <algorithm>
#include <cmath>

#include "data/semantic_kitti.hpp"

namespace glidr::sim {

namespace sk = data::semantic;

std::uint16_t Agent::semantic() const {
  switch (kind) {
    case AgentKind::Car:
      return moving ? sk::kMovingCar : sk::kCar;
    case AgentKind::Van:
      return moving ? sk::kMovingOtherVehicle : sk::kOtherVehicle;
    case AgentKind::Truck:
      return moving ? sk::kMovingTruck : sk::kTruck;
    case AgentKind::Cyclist:
      return moving ? sk::kMovingBicyclist : sk::kBicyclist;
    case AgentKind::Pedestrian:
      return moving ? sk::kMovingPerson : sk::kPerson;
    case AgentKind::Bus:
      return moving ? sk::kMovingBus : sk::kBus;
  }
  return sk::kUnlabeled;
}

void Agent::pose_at(double t, Eigen::Vector2f& where, float& heading) const {
  if (!moving) {
    where = position;
    heading = yaw;
    return;
  }
  float s = float(start + speed * t);
  if (!arc_at_frame.empty()) {
    const double f = std::clamp(t / frame_period, 0.0, double(arc_at_frame.size() - 1));
    const auto i = std::size_t(f);
    const float w = float(f - double(i));
    s = i + 1 < arc_at_frame.size() ? (1 - w) * arc_at_frame[i] + w * arc_at_frame[i + 1] : arc_at_frame[i];
  }
  where = route.point_at(s);
  heading = route.heading_at(s);
  if (lateral != 0.f) where += lateral * Eigen::Vector2f(-std::sin(heading), std::cos(heading));
}

Eigen::Vector2f Street::at(float t) const {
  if (!north_south) return {t, offset};
  return {offset + amplitude * std::sin(wavenumber * t + phase), t};
}

float Street::distance(const Eigen::Vector2f& p) const {
  if (!north_south) return std::fabs(p.y() - offset);
  const float slope = amplitude * wavenumber * std::cos(wavenumber * p.y() + phase);  // dx/dy
  return std::fabs(p.x() - at(p.y()).x()) / std::sqrt(1.f + slope * slope);
}

Eigen::Vector2f Town::node(int i, int j) const {
  return north_south[std::size_t(i)].at(east_west[std::size_t(j)].offset);
}

Path Town::edge(const Eigen::Vector2i& a, const Eigen::Vector2i& b) const {
  std::vector<Eigen::Vector2f> points;
  if (a.x() == b.x()) {  // along north-south street a.x()
    const Street& street = north_south[std::size_t(a.x())];
    const float y0 = east_west[std::size_t(a.y())].offset, y1 = east_west[std::size_t(b.y())].offset;
    const int steps = std::max(2, int(std::fabs(y1 - y0) / 2.f));
    for (int k = 0; k <= steps; ++k) points.push_back(street.at(y0 + (y1 - y0) * float(k) / float(steps)));
  } else {
    points = {node(a.x(), a.y()), node(b.x(), b.y())};
  }
  return Path(std::move(points));
}

Path Town::random_route(std::mt19937_64& rng, float min_length) const {
  const int nx = int(north_south.size()), ny = int(east_west.size());
  std::uniform_int_distribution<int> pick_x(0, nx - 1), pick_y(0, ny - 1);
  Eigen::Vector2i at, previous(-1, -1);
  at.y() = pick_y(rng);  // y before x, one draw a statement: argument order is the compiler's
  at.x() = pick_x(rng);
  std::vector<Eigen::Vector2f> points = {node(at.x(), at.y())};
  float length = 0.f;
  const Eigen::Vector2i steps[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  Eigen::Vector2i heading(0, 0);
  while (length < min_length) {
    std::vector<Eigen::Vector2i> options;
    for (const auto& step : steps) {
      const Eigen::Vector2i next = at + step;
      if (next.x() < 0 || next.y() < 0 || next.x() >= nx || next.y() >= ny || next == previous) continue;
      options.push_back(step);
      if (step == heading) options.push_back(step);  // going straight on is twice as likely
    }
    if (options.empty()) std::swap(at, previous);  // dead end (1-street towns): turn back
    const Eigen::Vector2i step = options.empty()
                                     ? Eigen::Vector2i(previous - at)
                                     : options[std::uniform_int_distribution<std::size_t>(0, options.size() - 1)(rng)];
    const Eigen::Vector2i next = at + step;
    const Path e = edge(at, next);
    points.insert(points.end(), e.points().begin() + 1, e.points().end());
    length += e.length();
    previous = at;
    at = next;
    heading = step;
  }
  return Path(std::move(points)).smoothed(1.f, 6.f);
}

float Town::street_distance(const Eigen::Vector2f& p) const {
  float best = std::numeric_limits<float>::infinity();
  for (const auto& s : north_south) best = std::min(best, s.distance(p));
  for (const auto& s : east_west) best = std::min(best, s.distance(p));
  return best;
}

std::uint16_t Town::ground_class(const Eigen::Vector2f& p) const {
  const float hw = options.road_half_width;
  float best = std::numeric_limits<float>::infinity();
  const Street* nearest = nullptr;
  for (const auto* streets : {&north_south, &east_west})
    for (const auto& s : *streets) {
      const float d = s.distance(p);
      if (d < best) best = d, nearest = &s;
    }
  if (!nearest || best >= hw) return sk::kTerrain;
  if (best >= hw - 2.2f) return sk::kParking;
  // A dashed centre line: 3 m painted, 3 m gap, 15 cm wide, away from intersections.
  const float along = nearest->north_south ? p.y() : p.x();
  if (best < 0.075f && std::fmod(std::fabs(along), 6.f) < 3.f) {
    float second = std::numeric_limits<float>::infinity();
    for (const auto* streets : {&north_south, &east_west})
      for (const auto& s : *streets)
        if (&s != nearest) second = std::min(second, s.distance(p));
    if (second > hw) return sk::kLaneMarking;
  }
  return sk::kRoad;
}

float Town::ground_height(const Eigen::Vector2f& p) const {
  const float d = street_distance(p), hw = options.road_half_width;
  float undulation = 0.f;
  for (const auto& w : ground_waves) undulation += w.amplitude * std::sin(w.wavenumber * w.direction.dot(p) + w.phase);
  const float off_road = std::clamp((d - hw) / options.sidewalk_width, 0.f, 1.f);
  const float roughness = options.road_roughness + off_road * (options.terrain_roughness - options.road_roughness);
  return options.camber * std::max(0.f, hw - d) + roughness * undulation;
}

Mesh agent_mesh(AgentKind kind) {
  const Eigen::Vector2f o(0, 0);
  Mesh mesh;
  switch (kind) {
    case AgentKind::Car:
      mesh = box(o, 0, 4.3f, 1.8f, 0.25f, 1.0f);
      mesh.append(box({-0.2f, 0}, 0, 2.3f, 1.6f, 1.0f, 1.5f));
      break;
    case AgentKind::Van:
      mesh = box(o, 0, 5.2f, 2.0f, 0.3f, 2.2f);
      break;
    case AgentKind::Truck:
      mesh = box({-0.9f, 0}, 0, 6.0f, 2.5f, 0.5f, 3.3f);
      mesh.append(box({3.1f, 0}, 0, 1.8f, 2.4f, 0.4f, 2.8f));
      break;
    case AgentKind::Cyclist:
      mesh = box(o, 0, 1.7f, 0.5f, 0.3f, 1.0f);
      mesh.append(box(o, 0, 0.6f, 0.45f, 1.0f, 1.75f));
      break;
    case AgentKind::Pedestrian:
      mesh = cylinder(o, 0.25f, 0.f, 1.75f, 8);
      break;
    case AgentKind::Bus:
      mesh = box(o, 0, 11.5f, 2.55f, 0.35f, 3.1f);
      break;
  }
  return mesh;
}

}  // namespace glidr::sim
