#include "core/rotation_repr.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/LU>

namespace gendp {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Elementary rotations written out (independent of Eigen's AngleAxis).
Eigen::Matrix3d rot_x(double a) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}
Eigen::Matrix3d rot_y(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
Eigen::Matrix3d rot_z(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector4d q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Eigen::Matrix3d r;
  r << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),   //
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return r;
}

void expect_rotation(const Eigen::Matrix3d& r, double tol = 1e-12) {
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), tol);
  EXPECT_NEAR(r.determinant(), 1.0, tol);
}

TEST(RotationRepr, Rot6dIsTheFirstTwoColumns) {
  const Eigen::Matrix3d r = rot_z(0.3) * rot_y(-0.7) * rot_x(1.1);
  const Rot6d r6 = matrix_to_rot6d(r);
  EXPECT_EQ(r6[0], r(0, 0));
  EXPECT_EQ(r6[1], r(1, 0));
  EXPECT_EQ(r6[2], r(2, 0));
  EXPECT_EQ(r6[3], r(0, 1));
  EXPECT_EQ(r6[4], r(1, 1));
  EXPECT_EQ(r6[5], r(2, 1));
}

TEST(RotationRepr, Rot6dRoundTripsRandomRotations) {
  std::mt19937 rng(7);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Matrix3d r = random_rotation(rng);
    const Eigen::Matrix3d back = rot6d_to_matrix(matrix_to_rot6d(r));
    EXPECT_LT((back - r).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(RotationRepr, GramSchmidtOfNonOrthonormalColumns) {
  // a1 = (2, 0, 0), a2 = (1, 3, 0): b1 = x, b2 = y, b3 = z.
  Rot6d r6;
  r6 << 2, 0, 0, 1, 3, 0;
  EXPECT_LT((rot6d_to_matrix(r6) - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 500; ++i) {
    Rot6d v;
    for (int k = 0; k < 6; ++k) v[k] = u(rng);
    const Eigen::Matrix3d r = rot6d_to_matrix(v);
    expect_rotation(r);
    const Eigen::Vector3d a1 = v.head<3>(), a2 = v.tail<3>();
    // First column parallel to a1; second in span(a1, a2) on a2's side of a1.
    EXPECT_NEAR(r.col(0).dot(a1), a1.norm(), 1e-12);
    EXPECT_NEAR(r.col(2).dot(a2), 0.0, 1e-12);
    EXPECT_GT(r.col(1).dot(a2), 0.0);
  }
}

TEST(RotationRepr, DegenerateRot6dStillGivesARotation) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Rot6d zero = Rot6d::Zero();
  Rot6d parallel;
  parallel << 0, 1, 0, 0, 2, 0;
  Rot6d with_nan;
  with_nan << nan, 0, 0, 0, 1, 0;
  Rot6d second_nan;
  second_nan << 0, 0, 1, nan, 1, 0;
  for (const Rot6d& v : {zero, parallel, with_nan, second_nan}) {
    const Eigen::Matrix3d r = rot6d_to_matrix(v);
    ASSERT_TRUE(r.allFinite());
    expect_rotation(r);
  }
  EXPECT_LT((rot6d_to_matrix(zero).col(0) - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  // The first column survives when only the second is degenerate.
  EXPECT_LT((rot6d_to_matrix(parallel).col(0) - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((rot6d_to_matrix(second_nan).col(0) - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
}

TEST(RotationRepr, EulerIsStaticXyz) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d e(u(rng), u(rng) / 2, u(rng));
    const Eigen::Matrix3d expected = rot_z(e.z()) * rot_y(e.y()) * rot_x(e.x());
    EXPECT_LT((euler_xyz_to_matrix(e) - expected).cwiseAbs().maxCoeff(), 1e-14);
  }
  // Static axes: roll 90 deg maps y onto z; then yaw 90 deg maps x onto y.
  const Eigen::Matrix3d r = euler_xyz_to_matrix({kPi / 2, 0, kPi / 2});
  EXPECT_LT((r * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LT((r * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
}

TEST(RotationRepr, EulerRoundTripAndRanges) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d e(u(rng), 0.999 * u(rng) / 2, u(rng));
    const Eigen::Vector3d back = matrix_to_euler_xyz(euler_xyz_to_matrix(e));
    EXPECT_LT((back - e).cwiseAbs().maxCoeff(), 1e-9) << e.transpose();
  }
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d r = random_rotation(rng);
    const Eigen::Vector3d e = matrix_to_euler_xyz(r);
    EXPECT_LE(std::abs(e.y()), kPi / 2 + 1e-15);
    EXPECT_LE(std::abs(e.x()), kPi);
    EXPECT_LE(std::abs(e.z()), kPi);
    EXPECT_LT((euler_xyz_to_matrix(e) - r).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(RotationRepr, EulerAtGimbalLockReconstructsTheMatrix) {
  for (double pitch : {kPi / 2, -kPi / 2}) {
    for (double roll : {-2.0, 0.3, 1.4}) {
      for (double yaw : {-1.0, 0.0, 2.5}) {
        const Eigen::Matrix3d r = rot_z(yaw) * rot_y(pitch) * rot_x(roll);
        const Eigen::Vector3d e = matrix_to_euler_xyz(r);
        EXPECT_NEAR(e.y(), pitch, 1e-7);
        EXPECT_EQ(e.z(), 0.0);
        EXPECT_LT((euler_xyz_to_matrix(e) - r).cwiseAbs().maxCoeff(), 1e-7);
      }
    }
  }
}

TEST(RotationRepr, EulerAndRot6dConvenienceAgree) {
  const Eigen::Vector3d e(0.4, -0.2, 2.9);
  const Rot6d r6 = euler_xyz_to_rot6d(e);
  EXPECT_LT((r6 - matrix_to_rot6d(euler_xyz_to_matrix(e))).cwiseAbs().maxCoeff(), 0.0 + 1e-16);
  EXPECT_LT((rot6d_to_euler_xyz(r6) - e).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace gendp
