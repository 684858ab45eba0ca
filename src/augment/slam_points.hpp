#pragma once
// What an augmented frame gives odometry (`--slam-points`):
//   output  the network's points, the augmented static scan (the paper's choice);
//   masked  the input's own points that the mask calls static: measured points stay exact and
//           the dynamic ones go;
//   hybrid  the masked points, plus the network's points only where the input point is dynamic:
//           the static structure the objects hid;
//   guarded not a point set but a registration (odometry/pipeline.hpp), slam-eval's only, an
//           experiment: every input point, registered as the raw scan is unless the masked
//           points' own registration travels farther (traffic moving with the sensor).
// All on the network's input image (the sparse scan odometry would otherwise see), each input
// node labelled by the same mask as the raw points (mask/dynamic_mask.hpp) at its own pixel.
#include <string>

#include "augment/augmenter.hpp"

namespace glidr::augment {

enum class SlamPoints { Output, Masked, Hybrid, Guarded };
/// Throws Error for a name other than output, masked, hybrid and guarded.
SlamPoints parse_slam_points(const std::string& name);
/// The same for what publishes or writes points (glidr ros): guarded, slam-eval's experiment, is
/// refused too.
SlamPoints parse_point_set(const std::string& name);
std::string slam_points_name(SlamPoints which);

/// The points of `which`; throws Error for Guarded (a registration: input_points and the masked
/// points, given to the odometry together).
Scan slam_points(const Augmented& augmented, SlamPoints which);
/// Every point of the network's input image (the sparse scan).
Scan input_points(const Augmented& augmented);

}  // namespace glidr::augment
