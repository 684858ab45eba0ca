#include "odometry/pipeline.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "odometry/se3.hpp"

namespace glidr::odometry {

void OdometryOptions::validate() const {
  const auto require = [](bool ok, const char* field, const char* rule) {
    if (!ok) throw Error(std::string("odometry options: ") + field + " " + rule);
  };
  require(std::isfinite(max_range) && max_range > 0.0, "max_range", "must be a finite number > 0");
  require(min_range >= 0.0 && min_range < max_range, "min_range", "must be in [0, max_range)");
  require(std::isfinite(voxel_size) && voxel_size > 0.0, "voxel_size", "must be a finite number > 0");
  require(max_points_per_voxel >= 1 && max_points_per_voxel <= 255, "max_points_per_voxel", "must be in 1..255");
  require(std::isfinite(initial_threshold) && initial_threshold > 0.0, "initial_threshold",
          "must be a finite number > 0");
  require(std::isfinite(min_motion_th) && min_motion_th >= 0.0, "min_motion_th", "must be a finite number >= 0");
  require(std::isfinite(kernel_scale_factor) && kernel_scale_factor > 0.0, "kernel_scale_factor",
          "must be a finite number > 0");
  require(registration.max_iterations >= 1, "registration.max_iterations", "must be at least 1");
  require(registration.convergence_criterion > 0.0, "registration.convergence_criterion", "must be positive");
}

OdometryPipeline::OdometryPipeline(const OdometryOptions& config)
    : config_((config.validate(), config)),
      map_(config.voxel_size, config.max_points_per_voxel),
      threshold_(config.initial_threshold, config.min_motion_th, config.max_range) {}

FrameResult OdometryPipeline::register_frame(const Points3d& frame, const std::vector<double>* timestamps) {
  Points3d points;
  if (config_.deskew && !poses_.empty()) {
    points = deskew(frame, timestamps ? *timestamps : azimuth_timestamps(frame), T_prev_cur_);
  }
  const Points3d& sensor_points = points.empty() ? frame : points;
  const Points3d map_frame =
      voxel_downsample(range_filter(sensor_points, config_.min_range, config_.max_range), 0.5 * config_.voxel_size);
  const Points3d source = voxel_downsample(map_frame, 1.5 * config_.voxel_size);

  const Eigen::Matrix4d T_world_prev = poses_.empty() ? Eigen::Matrix4d::Identity() : poses_.back();
  const Eigen::Matrix4d guess = T_world_prev * T_prev_cur_;
  FrameResult result;
  result.sigma = threshold_.sigma();
  result.source_points = source.size();
  if (source.empty()) ++empty_frames_;
  const RegistrationResult icp = align_points_to_map(source, map_, guess, 3.0 * result.sigma,
                                                     config_.kernel_scale_factor * result.sigma, config_.registration);
  Eigen::Matrix4d pose = icp.T_world_lidar;
  // Keep R exactly orthonormal over thousands of chained products.
  pose.topLeftCorner<3, 3>() = Eigen::Quaterniond(pose.topLeftCorner<3, 3>()).normalized().toRotationMatrix();
  result.T_world_lidar = pose;
  result.iterations = icp.iterations;
  result.correspondences = icp.correspondences;

  if (!poses_.empty()) threshold_.update(se3_inverse(guess) * pose);
  map_.add_points(transform_points(map_frame, pose));
  map_.remove_far_from(pose.topRightCorner<3, 1>(), config_.max_range);
  T_prev_cur_ = se3_inverse(T_world_prev) * pose;
  poses_.push_back(pose);
  return result;
}

}  // namespace glidr::odometry
