#pragma once
// SE(3) and SO(3) in the few forms the odometry needs, written once and tested
// (tests/odometry/test_se3.cpp). Transforms are 4x4 homogeneous matrices named by frames:
// T_a_b maps coordinates in frame b to frame a, so T_a_c = T_a_b * T_b_c.
//
// A twist xi = (rho, phi) puts the translational part first, as Sophus (and so KISS-ICP) does:
//   exp(xi) = [ exp(phi^)  V(phi) rho ]     V(phi) = I + (1 - cos t)/t^2 K + (t - sin t)/t^3 K^2,
//             [ 0          1          ]     K = phi^, t = |phi|   (Barfoot, State Estimation, 7.1).
#include <Eigen/Core>

namespace glidr::odometry {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// The skew-symmetric matrix v^ with v^ w = v x w.
Eigen::Matrix3d hat(const Eigen::Vector3d& v);

/// Rodrigues: the rotation by |phi| radians about phi / |phi|.
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& phi);
/// The rotation vector of R, |phi| in [0, pi]; exact near 0 and near pi.
Eigen::Vector3d so3_log(const Eigen::Matrix3d& R);
/// The rotation angle of R in radians, in [0, pi] (atan2 form: accurate for small angles).
double rotation_angle(const Eigen::Matrix3d& R);

Eigen::Matrix4d se3_exp(const Vector6d& xi);
Vector6d se3_log(const Eigen::Matrix4d& T);

/// The inverse of a rigid transform: [R^T, -R^T t].
Eigen::Matrix4d se3_inverse(const Eigen::Matrix4d& T);

/// [R t; 0 1].
Eigen::Matrix4d make_transform(const Eigen::Matrix3d& R, const Eigen::Vector3d& t);

}  // namespace glidr::odometry
