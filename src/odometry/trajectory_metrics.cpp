#include "odometry/trajectory_metrics.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "odometry/se3.hpp"

namespace glidr::odometry {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

void require_same_length(const Trajectory& estimate, const Trajectory& ground_truth, const char* metric) {
  if (estimate.size() != ground_truth.size()) {
    throw Error(std::string(metric) + ": " + std::to_string(estimate.size()) + " estimated poses for " +
                std::to_string(ground_truth.size()) + " ground-truth poses");
  }
  if (estimate.empty()) throw Error(std::string(metric) + ": empty trajectory");
}

Eigen::Vector3d position(const Eigen::Matrix4d& T) { return T.topRightCorner<3, 1>(); }

double translation_norm(const Eigen::Matrix4d& T) { return T.topRightCorner<3, 1>().norm(); }
double angle_of(const Eigen::Matrix4d& T) { return rotation_angle(T.topLeftCorner<3, 3>()); }

}  // namespace

Eigen::Matrix4d umeyama_alignment(const std::vector<Eigen::Vector3d>& source,
                                  const std::vector<Eigen::Vector3d>& target) {
  if (source.size() != target.size() || source.empty())
    throw Error("umeyama_alignment: needs equally many source and target points, at least one");
  const double n = double(source.size());
  Eigen::Vector3d mean_s = Eigen::Vector3d::Zero(), mean_t = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    mean_s += source[i];
    mean_t += target[i];
  }
  mean_s /= n;
  mean_t /= n;
  // Cross-covariance Sigma = 1/n sum (t_i - mean_t)(s_i - mean_s)^T = U D V^T; R = U S V^T with
  // S = diag(1, 1, det(U) det(V)) so that R is a rotation (Umeyama 1991, scale c = 1).
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) sigma += (target[i] - mean_t) * (source[i] - mean_s).transpose();
  sigma /= n;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) S(2, 2) = -1.0;
  const Eigen::Matrix3d R = svd.matrixU() * S * svd.matrixV().transpose();
  return make_transform(R, mean_t - R * mean_s);
}

AbsoluteTrajectoryError absolute_trajectory_error(const Trajectory& estimate, const Trajectory& ground_truth) {
  require_same_length(estimate, ground_truth, "ATE");
  std::vector<Eigen::Vector3d> p, q;
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    p.push_back(position(estimate[i]));
    q.push_back(position(ground_truth[i]));
  }
  AbsoluteTrajectoryError ate;
  ate.T_gt_estimate = umeyama_alignment(p, q);
  const Eigen::Matrix3d R = ate.T_gt_estimate.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = ate.T_gt_estimate.topRightCorner<3, 1>();
  double sse = 0.0, sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double e = (R * p[i] + t - q[i]).norm();
    sse += e * e;
    sum += e;
    ate.max_m = std::max(ate.max_m, e);
  }
  ate.rmse_m = std::sqrt(sse / double(p.size()));
  ate.mean_m = sum / double(p.size());
  return ate;
}

RelativePoseError relative_pose_error(const Trajectory& estimate, const Trajectory& ground_truth, std::size_t delta) {
  require_same_length(estimate, ground_truth, "RPE");
  if (delta < 1) throw Error("RPE: delta must be at least 1 frame");
  RelativePoseError rpe;
  double trans_sse = 0.0, rot_sse = 0.0;
  for (std::size_t i = 0; i + delta < estimate.size(); ++i) {
    const Eigen::Matrix4d Q = se3_inverse(ground_truth[i]) * ground_truth[i + delta];
    const Eigen::Matrix4d P = se3_inverse(estimate[i]) * estimate[i + delta];
    const Eigen::Matrix4d E = se3_inverse(Q) * P;
    trans_sse += translation_norm(E) * translation_norm(E);
    rot_sse += angle_of(E) * angle_of(E);
    ++rpe.pairs;
  }
  if (rpe.pairs > 0) {
    rpe.trans_rmse_m = std::sqrt(trans_sse / double(rpe.pairs));
    rpe.rot_rmse_deg = std::sqrt(rot_sse / double(rpe.pairs)) * kRadToDeg;
  }
  return rpe;
}

KittiSegmentErrors kitti_segment_errors(const Trajectory& estimate, const Trajectory& ground_truth,
                                        std::size_t step_frames) {
  require_same_length(estimate, ground_truth, "KITTI errors");
  if (step_frames < 1) throw Error("KITTI errors: step must be at least 1 frame");
  // Path length along the ground truth up to each frame.
  std::vector<double> distance(ground_truth.size(), 0.0);
  for (std::size_t i = 1; i < ground_truth.size(); ++i)
    distance[i] = distance[i - 1] + (position(ground_truth[i]) - position(ground_truth[i - 1])).norm();

  KittiSegmentErrors errors;
  double t_sum = 0.0, r_sum = 0.0;
  for (std::size_t first = 0; first < ground_truth.size(); first += step_frames) {
    for (const double length : {100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0, 800.0}) {
      // The devkit's lastFrameFromSegmentLength: the first frame at least `length` farther on.
      const auto it = std::find_if(distance.begin() + std::ptrdiff_t(first), distance.end(),
                                   [&](double d) { return d > distance[first] + length; });
      if (it == distance.end()) continue;
      const std::size_t last = std::size_t(it - distance.begin());
      const Eigen::Matrix4d Q = se3_inverse(ground_truth[first]) * ground_truth[last];
      const Eigen::Matrix4d P = se3_inverse(estimate[first]) * estimate[last];
      const Eigen::Matrix4d E = se3_inverse(P) * Q;
      t_sum += translation_norm(E) / length;
      r_sum += angle_of(E) / length;
      ++errors.segments;
    }
  }
  if (errors.segments > 0) {
    errors.t_err_pct = 100.0 * t_sum / double(errors.segments);
    errors.r_err_deg_per_100m = 100.0 * kRadToDeg * r_sum / double(errors.segments);
  }
  return errors;
}

Trajectory camera_to_lidar_poses(const Trajectory& T_world_cam0, const Eigen::Matrix4d& T_cam0_velo) {
  // The general inverse: KITTI's Tr is rigid only to about 1e-7, and conjugating the identity
  // must give the identity.
  const Eigen::Matrix4d T_velo_cam0 = T_cam0_velo.inverse();
  Trajectory lidar;
  lidar.reserve(T_world_cam0.size());
  for (const Eigen::Matrix4d& P : T_world_cam0) lidar.push_back(T_velo_cam0 * P * T_cam0_velo);
  return lidar;
}

double path_length_m(const Trajectory& poses) {
  double length = 0;
  for (std::size_t i = 1; i < poses.size(); ++i)
    length += (poses[i].block<3, 1>(0, 3) - poses[i - 1].block<3, 1>(0, 3)).norm();
  return length;
}

double position_gap_rms_m(const Trajectory& estimate, const Trajectory& reference) {
  if (estimate.size() != reference.size())
    throw Error("trajectories of " + std::to_string(estimate.size()) + " and " + std::to_string(reference.size()) +
                " poses");
  if (estimate.empty()) return 0;
  const Eigen::Matrix4d E0 = estimate.front().inverse(), R0 = reference.front().inverse();
  double sum = 0;
  for (std::size_t i = 0; i < estimate.size(); ++i)
    sum += ((E0 * estimate[i]).block<3, 1>(0, 3) - (R0 * reference[i]).block<3, 1>(0, 3)).squaredNorm();
  return std::sqrt(sum / double(estimate.size()));
}

TrajectoryScore score_trajectory(const Trajectory& estimate, const Trajectory& ground_truth) {
  TrajectoryScore s;
  s.frames = estimate.size();
  s.distance_m = path_length_m(estimate);
  s.reference_distance_m = path_length_m(ground_truth);
  s.gap_rms_m = position_gap_rms_m(estimate, ground_truth);
  s.ate = absolute_trajectory_error(estimate, ground_truth);
  s.rpe = relative_pose_error(estimate, ground_truth);
  s.kitti = kitti_segment_errors(estimate, ground_truth);
  for (const auto& T : estimate) s.aligned.push_back(s.ate.T_gt_estimate * T);
  return s;
}

}  // namespace glidr::odometry
