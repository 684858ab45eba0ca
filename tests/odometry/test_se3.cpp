// SE(3): exp/log round trips, the exponential against small steps, inverse and hat.
#include "odometry/se3.hpp"
#include "scene.hpp"
#include "test_util.hpp"

namespace glidr::odometry {
namespace {

using namespace test;

// ---- SE(3) ------------------------------------------------------------------------------------

TEST(Se3, ExpLogRoundTripFromTinyToNearlyHalfTurnAngles) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (const double angle : {0.0, 1e-9, 1e-6, 1e-3, 0.1, 1.0, 2.0, 3.0, 3.1, kPi - 1e-4, kPi - 1e-7}) {
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3d axis =
          Eigen::Vector3d{normal(rng), normal(rng), normal(rng)}.normalized();  // braces: in order
      Vector6d xi;
      xi << normal(rng), normal(rng), normal(rng), angle * axis;
      const Eigen::Matrix4d T = se3_exp(xi);
      EXPECT_NEAR((T.topLeftCorner<3, 3>().transpose() * T.topLeftCorner<3, 3>() - Eigen::Matrix3d::Identity()).norm(),
                  0.0, 1e-12);
      const Vector6d back = se3_log(T);
      EXPECT_LT((back - xi).norm(), angle > 3.14 ? 1e-6 : 1e-9) << "angle " << angle << "\n" << back.transpose();
      EXPECT_LT((se3_exp(back) - T).norm(), 1e-10);
      EXPECT_NEAR(rotation_angle(T.topLeftCorner<3, 3>()), angle, 1e-9);
    }
  }
}

TEST(Se3, ExpMatchesAFiniteCompositionOfSmallSteps) {
  // exp(M) = lim (I + M/n)^n: 2^24 first-order steps, composed by squaring 24 times.
  Vector6d xi;
  xi << 0.7, -1.2, 0.4, 0.3, -0.9, 1.4;
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M.topLeftCorner<3, 3>() = hat(xi.tail<3>());
  M.topRightCorner<3, 1>() = xi.head<3>();
  Eigen::Matrix4d step = Eigen::Matrix4d::Identity() + M / double(1 << 24);
  for (int i = 0; i < 24; ++i) step = step * step;
  EXPECT_LT((se3_exp(xi) - step).norm(), 1e-6);
  EXPECT_TRUE(so3_exp(xi.tail<3>()).isApprox(rot(xi.tail<3>().norm(), xi.tail<3>()), 1e-12));
  // The group law: exp(a xi) exp(b xi) = exp((a + b) xi).
  EXPECT_LT((se3_exp(0.3 * xi) * se3_exp(0.7 * xi) - se3_exp(xi)).norm(), 1e-12);
}

TEST(Se3, InverseAndHat) {
  const Eigen::Matrix4d T = pose(rot(0.8, {1, 2, 3}), {4, -5, 6});
  EXPECT_TRUE((se3_inverse(T) * T).isApprox(Eigen::Matrix4d::Identity(), 1e-12));
  const Eigen::Vector3d v(1, 2, 3), w(-4, 0.5, 2);
  EXPECT_TRUE((hat(v) * w).isApprox(v.cross(w)));
}

}  // namespace
}  // namespace glidr::odometry
