#include "odometry/adaptive_threshold.hpp"

#include <cmath>

#include "odometry/se3.hpp"

namespace glidr::odometry {

AdaptiveThreshold::AdaptiveThreshold(double initial_threshold, double min_motion_th, double max_range)
    : min_motion_th_(min_motion_th), max_range_(max_range), model_sse_(initial_threshold * initial_threshold) {}

double AdaptiveThreshold::model_error(const Eigen::Matrix4d& T, double max_range) {
  const double theta = rotation_angle(T.topLeftCorner<3, 3>());
  return T.topRightCorner<3, 1>().norm() + 2.0 * max_range * std::sin(0.5 * theta);
}

void AdaptiveThreshold::update(const Eigen::Matrix4d& T_guess_pose) {
  const double error = model_error(T_guess_pose, max_range_);
  if (error > min_motion_th_) {
    model_sse_ += error * error;
    ++samples_;
  }
}

double AdaptiveThreshold::sigma() const { return std::sqrt(model_sse_ / double(samples_)); }

}  // namespace glidr::odometry
