#include "train/gripper_half_turns.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/rotation_repr.h"

namespace gendp::train {
namespace {

// Actions (T, 10) of top-down grasps at the given yaws (rad), xyz = (t, 0, 0), gripper 0.04.
torch::Tensor actions_at(const std::vector<double>& yaws) {
  auto a = torch::zeros({static_cast<long>(yaws.size()), 10});
  for (std::size_t t = 0; t < yaws.size(); ++t) {
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(yaws[t], Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Rot6d r6 = matrix_to_rot6d(r);
    a[t][0] = static_cast<float>(t);
    for (int k = 0; k < 6; ++k) a[t][3 + k] = static_cast<float>(r6[k]);
    a[t][9] = 0.04f;
  }
  return a;
}

Eigen::Matrix3d rotation_of(const torch::Tensor& a, long t) {
  Rot6d r6;
  for (int k = 0; k < 6; ++k) r6[k] = a[t][3 + k].item<double>();
  return rot6d_to_matrix(r6);
}

TEST(GripperHalfTurns, TheSameGraspRecordedBothWaysGetsOneRotation) {
  // Yaws near 0.2 rad, some recorded half a turn away (as a demonstrator's choice may be).
  const std::vector<double> yaws = {0.2, 0.25, 0.2 + M_PI, 0.3, 0.1 - M_PI, 0.15};
  std::vector<EpisodeTensors> eps(1);
  eps[0].actions = actions_at(yaws);
  const torch::Tensor before = eps[0].actions.clone();
  const Eigen::Vector3d u = half_turn_reference_axis(eps, 1);
  // The principal axis of the x axes: along yaw ~0.2 (either sign).
  EXPECT_GT(std::fabs(u.dot(Eigen::Vector3d(std::cos(0.2), std::sin(0.2), 0))), 0.99);
  torch::Tensor& a = eps[0].actions;
  const std::int64_t changed = canonicalize_half_turns(a, 1, u);
  EXPECT_EQ(changed, u.x() > 0 ? 2 : 4);
  for (long t = 0; t < a.size(0); ++t) {
    const Eigen::Matrix3d r = rotation_of(a, t), r0 = rotation_of(before, t);
    // One side of the reference, the same TCP axis, the same or the half-turned rotation.
    EXPECT_GE(r.col(0).dot(u), 0.0) << t;
    EXPECT_LT((r.col(2) - r0.col(2)).norm(), 1e-6) << t;
    const double d = Eigen::AngleAxisd(r0.transpose() * r).angle();
    EXPECT_TRUE(d < 1e-5 || std::fabs(d - M_PI) < 1e-5) << t << ": " << d;
    // Position and gripper untouched.
    EXPECT_EQ(a[t][0].item<float>(), before[t][0].item<float>());
    EXPECT_EQ(a[t][9].item<float>(), before[t][9].item<float>());
  }
  // After it every row is within a quarter turn of its neighbours: one representative.
  for (long t = 1; t < a.size(0); ++t) {
    const double d =
        Eigen::AngleAxisd(rotation_of(a, t - 1).transpose() * rotation_of(a, t)).angle();
    EXPECT_LT(d, 0.5) << t;
  }
}

TEST(GripperHalfTurns, NoFramesGiveAZeroAxisAndChangeNothing) {
  std::vector<EpisodeTensors> eps;
  EXPECT_EQ(half_turn_reference_axis(eps, 1), Eigen::Vector3d::Zero());
  auto a = actions_at({0.0, 3.0});
  EXPECT_EQ(canonicalize_half_turns(a, 1, Eigen::Vector3d::Zero()), 0);
}

}  // namespace
}  // namespace gendp::train
