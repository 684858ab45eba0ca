#include "odometry/se3.hpp"

#include <cmath>

namespace glidr::odometry {
namespace {
// Below this angle the closed forms lose digits to cancellation; their Taylor series are used.
constexpr double kSmallAngle = 1e-5;
}  // namespace

Eigen::Matrix3d hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& phi) {
  const double t = phi.norm();
  const Eigen::Matrix3d K = hat(phi);
  // R = I + sin t / t K + (1 - cos t) / t^2 K^2
  const double a = t < kSmallAngle ? 1.0 - t * t / 6.0 : std::sin(t) / t;
  const double b = t < kSmallAngle ? 0.5 - t * t / 24.0 : (1.0 - std::cos(t)) / (t * t);
  return Eigen::Matrix3d::Identity() + a * K + b * K * K;
}

double rotation_angle(const Eigen::Matrix3d& R) {
  // sin t = |vee(R - R^T)| / 2, cos t = (trace R - 1) / 2.
  const Eigen::Vector3d w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * w.norm(), 0.5 * (R.trace() - 1.0));
}

Eigen::Vector3d so3_log(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));  // 2 sin t * axis
  const double t = rotation_angle(R);
  if (t < kSmallAngle) return 0.5 * (1.0 + t * t / 6.0) * w;  // t / (2 sin t) ~ (1 + t^2/6) / 2
  if (t < 3.0) return t / (2.0 * std::sin(t)) * w;
  // Near pi, sin t vanishes: read the axis from the symmetric part, (R + R^T)/2 - cos t I =
  // (1 - cos t) a a^T, taking its largest column for accuracy and the sign from w.
  const Eigen::Matrix3d S = 0.5 * (R + R.transpose()) - std::cos(t) * Eigen::Matrix3d::Identity();
  int k = 0;
  S.diagonal().maxCoeff(&k);
  Eigen::Vector3d axis = S.col(k).normalized();
  if (axis.dot(w) < 0.0) axis = -axis;
  return t * axis;
}

Eigen::Matrix4d se3_exp(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>(), phi = xi.tail<3>();
  const double t = phi.norm();
  const Eigen::Matrix3d K = hat(phi);
  const double b = t < kSmallAngle ? 0.5 - t * t / 24.0 : (1.0 - std::cos(t)) / (t * t);
  const double c = t < kSmallAngle ? 1.0 / 6.0 - t * t / 120.0 : (t - std::sin(t)) / (t * t * t);
  const Eigen::Matrix3d V = Eigen::Matrix3d::Identity() + b * K + c * K * K;
  return make_transform(so3_exp(phi), V * rho);
}

Vector6d se3_log(const Eigen::Matrix4d& T) {
  const Eigen::Vector3d phi = so3_log(T.topLeftCorner<3, 3>());
  const double t = phi.norm();
  const Eigen::Matrix3d K = hat(phi);
  // V^-1 = I - K/2 + (1/t^2) (1 - (t/2) cot(t/2)) K^2
  const double d =
      t < kSmallAngle ? 1.0 / 12.0 + t * t / 720.0 : (1.0 - 0.5 * t * std::sin(t) / (1.0 - std::cos(t))) / (t * t);
  const Eigen::Matrix3d V_inv = Eigen::Matrix3d::Identity() - 0.5 * K + d * K * K;
  Vector6d xi;
  xi << V_inv * T.topRightCorner<3, 1>(), phi;
  return xi;
}

Eigen::Matrix4d se3_inverse(const Eigen::Matrix4d& T) {
  const Eigen::Matrix3d Rt = T.topLeftCorner<3, 3>().transpose();
  return make_transform(Rt, -Rt * T.topRightCorner<3, 1>());
}

Eigen::Matrix4d make_transform(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = t;
  return T;
}

}  // namespace glidr::odometry
