#pragma once
// KISS-ICP's adaptive correspondence threshold (Vizzo et al., RA-L 2023,
// "adaptive threshold"): sigma = sqrt(model_sse / num_samples), the RMS of how far the constant-velocity
// guess was from the registered pose, measured as the largest displacement that the deviation
// T = guess^-1 * pose causes to a point at max_range:  |t| + 2 max_range sin(theta / 2).
// It starts at model_sse = initial_threshold^2 with one sample; deviations of min_motion_th or
// less (a standing sensor) are not counted.
#include <Eigen/Core>
#include <cstddef>

namespace glidr::odometry {

class AdaptiveThreshold {
 public:
  AdaptiveThreshold(double initial_threshold, double min_motion_th, double max_range);

  /// Adds the deviation of one frame's guess from its registered pose, T_guess_pose.
  void update(const Eigen::Matrix4d& T_guess_pose);
  /// sigma, metres: ICP keeps correspondences within 3 sigma and weighs with kernel scale sigma.
  double sigma() const;
  std::size_t samples() const { return samples_; }

  /// |t| + 2 max_range sin(theta / 2) of a transform (KISS-ICP's bound on point displacement).
  static double model_error(const Eigen::Matrix4d& T, double max_range);

 private:
  double min_motion_th_, max_range_;
  double model_sse_;
  std::size_t samples_ = 1;
};

}  // namespace glidr::odometry
