#pragma once
// A bird's-eye picture of a trajectory over its ground truth, for `glidr odometry --png`.
#include <string>
#include <vector>

#include "data/png.hpp"
#include "odometry/trajectory_metrics.hpp"

namespace glidr::odometry {

/// The world x-y plane seen from above (x up, y to the left, equal scales, a 5 % margin), `size`
/// pixels square on white: the ground truth (when given) as a wide grey line, the estimate over it
/// coloured from dark blue (first frame) to green (last), a black square at the start, and the
/// title with a legend in the top left corner.
/// Pass the estimate already aligned to the ground truth (AbsoluteTrajectoryError::T_gt_estimate).
data::RgbImage trajectory_picture(const Trajectory& estimate, const Trajectory* ground_truth, const std::string& title,
                                  int size = 800);

struct NamedTrajectory {
  std::string name;
  Trajectory poses;  // aligned to the ground truth
  data::Rgb colour;
};

/// Several estimates over one ground truth (grey, named `reference` in the legend), each in its
/// colour, under a title and a legend.
data::RgbImage trajectories_picture(const std::vector<NamedTrajectory>& estimates, const Trajectory* ground_truth,
                                    const std::string& title, int size = 800,
                                    const std::string& reference = "ground truth");

}  // namespace glidr::odometry
