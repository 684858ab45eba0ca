#pragma once
// What an augmented frame gives odometry (`--slam-points`):
//   output  the network's points, the augmented static scan (the paper's choice);
//   masked  the input's own points that the mask calls static: measured points stay exact and
//           the dynamic ones go;
//   hybrid  the masked points, plus the network's points only where the input point is dynamic:
//           the static structure the objects hid.
// All on the network's input image (the sparse scan odometry would otherwise see), each input
// node labelled by the same mask as the raw points (mask/dynamic_mask.hpp) at its own pixel.
#include <string>

#include "augment/augmenter.hpp"

namespace glidr::augment {

enum class SlamPoints { Output, Masked, Hybrid };
/// Throws Error for a name other than output, masked and hybrid.
SlamPoints parse_slam_points(const std::string& name);
std::string slam_points_name(SlamPoints which);

Scan slam_points(const Augmented& augmented, SlamPoints which);

}  // namespace glidr::augment
