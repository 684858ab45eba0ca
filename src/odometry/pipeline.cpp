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
  require(std::isfinite(guard_margin) && guard_margin >= 0.0, "guard_margin", "must be a finite number >= 0 (m)");
  require(std::isfinite(guard_max_gain) && guard_max_gain >= 0.0, "guard_max_gain", "must be a finite number >= 0 (m)");
  require(std::isfinite(confirm_sigmas) && confirm_sigmas >= 0.0, "confirm_sigmas", "must be a finite number >= 0");
  require(guard_min_constraint >= 0.0 && guard_min_constraint <= 1.0, "guard_min_constraint", "must be in [0, 1]");
  require(registration.max_iterations >= 1, "registration.max_iterations", "must be at least 1");
  require(registration.convergence_criterion > 0.0, "registration.convergence_criterion", "must be positive");
}

OdometryPipeline::OdometryPipeline(const OdometryOptions& config)
    : config_((config.validate(), config)),
      map_(config.voxel_size, config.max_points_per_voxel),
      static_map_(config.voxel_size, config.max_points_per_voxel),
      threshold_(config.initial_threshold, config.min_motion_th, config.max_range) {}

OdometryPipeline::Prepared OdometryPipeline::prepare(const Points3d& frame,
                                                     const std::vector<double>* timestamps) const {
  Points3d points;
  if (config_.deskew && !poses_.empty()) {
    points = deskew(frame, timestamps ? *timestamps : azimuth_timestamps(frame), T_prev_cur_);
  }
  const Points3d& sensor_points = points.empty() ? frame : points;
  Prepared out;
  out.map_frame =
      voxel_downsample(range_filter(sensor_points, config_.min_range, config_.max_range), 0.5 * config_.voxel_size);
  out.source = voxel_downsample(out.map_frame, 1.5 * config_.voxel_size);
  return out;
}

Eigen::Matrix4d OdometryPipeline::previous_pose() const {
  return poses_.empty() ? Eigen::Matrix4d::Identity() : poses_.back();
}

Eigen::Matrix4d OdometryPipeline::guess() const { return previous_pose() * T_prev_cur_; }

RegistrationResult OdometryPipeline::align(const Points3d& source, const VoxelHashMap& map,
                                           const Eigen::Matrix4d& guess) const {
  RegistrationResult icp = align_points_to_map(source, map, guess, max_distance(), kernel(), config_.registration);
  // Keep R exactly orthonormal over thousands of chained products.
  Eigen::Matrix4d& pose = icp.T_world_lidar;
  pose.topLeftCorner<3, 3>() = Eigen::Quaterniond(pose.topLeftCorner<3, 3>()).normalized().toRotationMatrix();
  return icp;
}

void OdometryPipeline::advance(const Eigen::Matrix4d& guess, const Eigen::Matrix4d& pose) {
  if (!poses_.empty()) threshold_.update(se3_inverse(guess) * pose);
  map_.remove_far_from(pose.topRightCorner<3, 1>(), config_.max_range);
  static_map_.remove_far_from(pose.topRightCorner<3, 1>(), config_.max_range);
  T_prev_cur_ = se3_inverse(previous_pose()) * pose;
  poses_.push_back(pose);
}

FrameResult OdometryPipeline::frame_result(const Points3d& source, const RegistrationResult& icp) {
  FrameResult result;
  result.sigma = threshold_.sigma();
  result.source_points = source.size();
  if (source.empty()) ++empty_frames_;
  result.T_world_lidar = icp.T_world_lidar;
  result.iterations = icp.iterations;
  result.correspondences = icp.correspondences;
  return result;
}

FrameResult OdometryPipeline::register_frame(const Points3d& frame, const std::vector<double>* timestamps) {
  const Prepared prepared = prepare(frame, timestamps);
  const Eigen::Matrix4d from = guess();
  const RegistrationResult icp = align(prepared.source, map_, from);
  const FrameResult result = frame_result(prepared.source, icp);
  map_.add_points(transform_points(prepared.map_frame, icp.T_world_lidar));
  advance(from, icp.T_world_lidar);
  return result;
}

namespace {

/// How far `pose` lies from `previous`, metres.
double travelled(const Eigen::Matrix4d& previous, const Eigen::Matrix4d& pose) {
  return (pose.topRightCorner<3, 1>() - previous.topRightCorner<3, 1>()).norm();
}

}  // namespace

FrameResult OdometryPipeline::register_frame(const Points3d& frame, const Points3d& static_points) {
  const Prepared all = prepare(frame, nullptr), still = prepare(static_points, nullptr);
  const Eigen::Matrix4d from = guess();
  const RegistrationResult icp = align(all.source, map_, from);
  const RegistrationResult icp_static = align(still.source, static_map_, from);
  const Eigen::Matrix4d previous = previous_pose();
  const double motion_all = travelled(previous, icp.T_world_lidar),
               motion_static = travelled(previous, icp_static.T_world_lidar);
  // Taken only as far as a vehicle accelerates: a static registration that slides along an
  // unconstrained road travels farther every frame, and the guess would follow it away.
  const double guess_step = travelled(previous, from);
  // Taken only where the static points pin the motion between the two poses (a road and the
  // facades along it do not); that test, a pass over their map neighbourhoods, runs last.
  const auto pinned = [&] {
    const Eigen::Vector3d disagreement =
        icp_static.T_world_lidar.topRightCorner<3, 1>() - icp.T_world_lidar.topRightCorner<3, 1>();
    return constraint_along(still.source, static_map_, icp_static.T_world_lidar, disagreement, config_.voxel_size) >=
           config_.guard_min_constraint;
  };
  const bool overruled = !static_map_.empty() && !still.source.empty() &&
                         motion_static - motion_all > config_.guard_margin &&
                         motion_static <= guess_step + config_.guard_max_gain && pinned();
  const RegistrationResult& kept = overruled ? icp_static : icp;
  FrameResult result = frame_result(all.source, kept);
  result.motion_all_m = motion_all;
  result.motion_static_m = motion_static;
  result.overruled = overruled;
  overruled_frames_ += overruled;
  map_.add_points(transform_points(overruled ? still.map_frame : all.map_frame, kept.T_world_lidar));
  static_map_.add_points(transform_points(still.map_frame, kept.T_world_lidar));
  advance(from, kept.T_world_lidar);
  return result;
}

FrameResult OdometryPipeline::register_confirmed(const Points3d& static_points, const Points3d& dynamic_points) {
  const Prepared still = prepare(static_points, nullptr), moving = prepare(dynamic_points, nullptr);
  const Eigen::Matrix4d from = guess();
  const RegistrationResult first = align(still.source, map_, from);
  // The dynamic points that land on the map at `pose`.
  const double reach_sq = std::pow(config_.confirm_sigmas * threshold_.sigma(), 2);
  const auto confirmed = [&](const Points3d& points, const Eigen::Matrix4d& pose) {
    Points3d kept;
    for (const auto& p : points) {
      Eigen::Vector3d q;
      double d2 = 0.0;
      if (map_.empty() ||
          (map_.nearest(pose.topLeftCorner<3, 3>() * p + pose.topRightCorner<3, 1>(), q, d2) && d2 <= reach_sq))
        kept.push_back(p);
    }
    return kept;
  };
  Points3d source = still.source;
  const Points3d confirmed_source = confirmed(moving.source, first.T_world_lidar);
  source.insert(source.end(), confirmed_source.begin(), confirmed_source.end());
  const RegistrationResult icp = confirmed_source.empty() ? first : align(source, map_, first.T_world_lidar);
  FrameResult result = frame_result(source, icp);
  result.confirmed_points = confirmed_source.size();
  Points3d map_frame = still.map_frame;
  const Points3d confirmed_map = confirmed(moving.map_frame, icp.T_world_lidar);
  map_frame.insert(map_frame.end(), confirmed_map.begin(), confirmed_map.end());
  map_.add_points(transform_points(map_frame, icp.T_world_lidar));
  advance(from, icp.T_world_lidar);
  return result;
}

}  // namespace glidr::odometry
