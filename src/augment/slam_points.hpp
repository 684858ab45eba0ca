#pragma once
// What an augmented frame gives odometry (`--slam-points`):
//   output  the network's points, the augmented static scan (the paper's choice);
//   masked  the input's own points that the mask calls static: measured points stay exact and
//           the dynamic ones go;
//   hybrid  the masked points, plus the network's points only where the input point is dynamic:
//           the static structure the objects hid;
//   guarded not a point set but a registration (odometry/pipeline.hpp), slam-eval's only, an
//           experiment: every input point, registered as the raw scan is unless the masked
//           points' own registration travels farther (traffic moving with the sensor);
//   confirmed  a registration too, slam-eval's only, an experiment: the masked points, and the
//           dynamic ones that land on the map at the masked points' pose (a parked car).
// All on the network's input image (the sparse scan odometry would otherwise see), each input
// node labelled by the same mask as the raw points (mask/dynamic_mask.hpp) at its own pixel.
#include <string>

#include "augment/augmenter.hpp"

namespace glidr::augment {

enum class SlamPoints { Output, Masked, Hybrid, Guarded, Confirmed };
/// Throws Error for a name other than output, masked, hybrid, guarded and confirmed.
SlamPoints parse_slam_points(const std::string& name);
/// The same for what publishes or writes points (glidr ros): the registrations, slam-eval's
/// experiments, are refused too.
SlamPoints parse_point_set(const std::string& name);
std::string slam_points_name(SlamPoints which);
/// Guarded and Confirmed: registrations of the input's points, not a point set.
inline bool is_registration(SlamPoints which) { return which == SlamPoints::Guarded || which == SlamPoints::Confirmed; }

/// The points of `which`; throws Error for a registration (input_points and the masked points,
/// given to the odometry together).
Scan slam_points(const Augmented& augmented, SlamPoints which);
/// Every point of the network's input image (the sparse scan), or only those the mask calls
/// dynamic.
Scan input_points(const Augmented& augmented, bool dynamic_only = false);

}  // namespace glidr::augment
