#include "core/gripper_symmetry.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace gendp {
namespace {

double angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

const Eigen::Matrix3d kHalfTurn = Eigen::Vector3d(-1, -1, 1).asDiagonal();

// A top-down grasp (TCP z down) at yaw y, tilted a little as the Hang Mug oracle tilts.
Eigen::Matrix3d top_down(double yaw, double tilt) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

TEST(GripperSymmetry, AHalfTurnedTargetComesBackAsTheTargetNearTheCurrentRotation) {
  const Eigen::Matrix3d from = top_down(-0.27, 0.1);
  const Eigen::Matrix3d target = top_down(-0.25, 0.12);  // 1-2 degrees away
  // The policy's sample half a turn about the TCP z: returned as the near one.
  const Eigen::Matrix3d sampled = target * kHalfTurn;
  ASSERT_GT(angle_between(from, sampled), 3.0);
  const Eigen::Matrix3d got = nearest_gripper_equivalent(sampled, from);
  EXPECT_LT(angle_between(got, target), 1e-12);
  EXPECT_LT(angle_between(from, got), 0.05);
  // The TCP axis is the same for both: the fingers approach along the same line.
  EXPECT_LT((got.col(2) - sampled.col(2)).norm(), 1e-12);
  EXPECT_NEAR(got.determinant(), 1.0, 1e-12);
}

TEST(GripperSymmetry, TargetsLessThanAQuarterTurnAwayAreReturnedUnchanged) {
  const Eigen::Matrix3d from = top_down(0.3, 0.0);
  for (double d : {0.0, 0.2, 0.8, 1.5}) {
    const Eigen::Matrix3d target = top_down(0.3 + d, 0.05);
    const Eigen::Matrix3d got = nearest_gripper_equivalent(target, from);
    EXPECT_EQ(got, target) << "yaw step " << d;
  }
  // Beyond a quarter turn about the axis the half-turn is nearer: 2.0 rad -> -1.14 rad.
  const Eigen::Matrix3d far = top_down(0.3 + 2.0, 0.0);
  const Eigen::Matrix3d got = nearest_gripper_equivalent(far, from);
  EXPECT_NEAR(angle_between(from, got), M_PI - 2.0, 1e-9);
}

}  // namespace
}  // namespace gendp
