#include "augment/slam_points.hpp"

#include "core/error.hpp"

namespace glidr::augment {

SlamPoints parse_slam_points(const std::string& name) {
  if (name == "output") return SlamPoints::Output;
  if (name == "masked") return SlamPoints::Masked;
  if (name == "hybrid") return SlamPoints::Hybrid;
  if (name == "guarded") return SlamPoints::Guarded;
  if (name == "confirmed") return SlamPoints::Confirmed;
  throw Error("unknown SLAM input '" + name + "' (known: output, masked, hybrid, guarded, confirmed)");
}

SlamPoints parse_point_set(const std::string& name) {
  const SlamPoints which = parse_slam_points(name);
  if (is_registration(which))
    throw Error(slam_points_name(which) +
                " is an experimental registration of glidr slam-eval only, not points to publish "
                "(experiments/guarded)");
  return which;
}

std::string slam_points_name(SlamPoints which) {
  switch (which) {
    case SlamPoints::Output:
      return "output";
    case SlamPoints::Masked:
      return "masked";
    case SlamPoints::Hybrid:
      return "hybrid";
    case SlamPoints::Guarded:
      return "guarded";
    case SlamPoints::Confirmed:
      return "confirmed";
  }
  return "output";
}

Scan slam_points(const Augmented& a, SlamPoints which) {
  if (which == SlamPoints::Output) return a.points;
  if (is_registration(which))
    throw Error("the " + slam_points_name(which) +
                " SLAM input is a registration of the input's masked and other points, not a point set");
  Scan points;
  for (std::size_t p = 0; p < a.input.valid.size(); ++p) {
    if (!a.input.valid[p]) continue;
    const bool dynamic = a.node_labels[p] == mask::kDynamicLabel;
    const float* in = a.input.xyz.data() + 3 * p;
    const float* out = a.output.xyz.data() + 3 * p;
    if (!dynamic)
      points.push_back({in[0], in[1], in[2], a.input_intensity[p]});
    else if (which == SlamPoints::Hybrid && a.output.valid[p])
      points.push_back({out[0], out[1], out[2], a.input_intensity[p]});
  }
  return points;
}

Scan input_points(const Augmented& a, bool dynamic_only) {
  Scan points;
  for (std::size_t p = 0; p < a.input.valid.size(); ++p) {
    if (!a.input.valid[p] || (dynamic_only && a.node_labels[p] != mask::kDynamicLabel)) continue;
    const float* in = a.input.xyz.data() + 3 * p;
    points.push_back({in[0], in[1], in[2], a.input_intensity[p]});
  }
  return points;
}

}  // namespace glidr::augment
