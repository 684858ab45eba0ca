#include "sim/lidar.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace glidr::sim {

float LidarModel::elevation(int beam) const {
  const float up = fov_up_deg * float(M_PI) / 180.f, down = fov_down_deg * float(M_PI) / 180.f;
  return beams > 1 ? up + (down - up) * float(beam) / float(beams - 1) : up;
}

float LidarModel::azimuth(int column) const {
  return float(M_PI) * (1.f - 2.f * (float(column) + 0.5f) / float(columns));
}

Eigen::Vector3f LidarModel::direction(int beam, int column) const {
  const float e = elevation(beam), a = azimuth(column);
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

void LidarModel::validate() const {
  auto bad = [&](const std::string& what) { throw Error("sensor '" + name + "': " + what); };
  if (beams < 1) bad("needs at least one beam");
  if (columns < 1) bad("needs at least one column");
  if (!(std::isfinite(max_range) && max_range > 0)) bad("max range must be a finite number > 0");
  if (!(min_range >= 0) || min_range >= max_range) bad("min range must be in [0, max range)");
  if (!(std::isfinite(range_noise) && range_noise >= 0)) bad("range noise must be a finite number >= 0");
  if (!(dropout >= 0 && dropout < 1)) bad("dropout must be in [0, 1)");
  if (!(fov_up_deg > fov_down_deg) || fov_up_deg > 90 || fov_down_deg < -90)
    bad("field of view must satisfy -90 <= down < up <= 90");
}

LidarModel lidar_model(const std::string& spec) {
  LidarModel model;
  if (spec == "hdl64") return model;
  if (spec == "vlp16") {
    model.name = "vlp16";
    model.beams = 16;
    model.fov_up_deg = 15.f;
    model.fov_down_deg = -15.f;
    return model;
  }
  if (spec.rfind("custom:", 0) == 0) {
    std::istringstream in(spec.substr(7));
    char c1 = 0, c2 = 0, c3 = 0;
    model.name = spec;
    if (!(in >> model.beams >> c1 >> model.fov_up_deg >> c2 >> model.fov_down_deg >> c3 >> model.columns) ||
        c1 != ':' || c2 != ':' || c3 != ':' || !in.eof()) {
      throw Error("sensor '" + spec + "': expected custom:BEAMS:UP_DEG:DOWN_DEG:COLUMNS");
    }
    model.validate();
    return model;
  }
  throw Error("unknown sensor '" + spec + "' (known: hdl64, vlp16, custom:BEAMS:UP:DOWN:COLUMNS)");
}

}  // namespace glidr::sim
