#include "train/scene_augmentation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>

#include "core/init_error.h"
#include "core/rotation_repr.h"
#include "train/policy_trainer.h"

namespace gendp::train {
namespace {

Eigen::Isometry3d target_of(const torch::Tensor& a, long row, int arm) {
  Rot6d r6;
  for (int k = 0; k < 6; ++k) r6[k] = a[row][arm * 10 + 3 + k].item<double>();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rot6d_to_matrix(r6);
  for (int k = 0; k < 3; ++k) t.translation()[k] = a[row][arm * 10 + k].item<double>();
  return t;
}

TEST(SceneAugmentation, MovesFieldAndTargetsTogetherAndNothingElse) {
  // Two observation frames of 5 points with xyz + 2 semantic channels; 3 action rows, 2 arms.
  torch::manual_seed(3);
  auto fields = torch::rand({2, 5, 5}) - 0.5;
  auto actions = torch::zeros({3, 20});
  for (long r = 0; r < 3; ++r) {
    for (int arm = 0; arm < 2; ++arm) {
      const Eigen::Matrix3d rot = (Eigen::AngleAxisd(0.3 * r + arm, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitX()))
                                      .toRotationMatrix();
      const Rot6d r6 = matrix_to_rot6d(rot);
      for (int k = 0; k < 3; ++k) actions[r][arm * 10 + k] = 0.1f * (r + 1) - 0.05f * k + arm;
      for (int k = 0; k < 6; ++k) actions[r][arm * 10 + 3 + k] = static_cast<float>(r6[k]);
      actions[r][arm * 10 + 9] = 0.01f * (r + 1);
    }
  }
  const auto f0 = fields.clone(), a0 = actions.clone();
  const PlanarMotion m{0.7, 0.03, -0.02};
  apply_planar_motion(m, fields, actions, 2);

  const Eigen::Isometry3d motion =
      Eigen::Translation3d(m.dx, m.dy, 0) * Eigen::AngleAxisd(m.yaw, Eigen::Vector3d::UnitZ());
  // Every point moved by the motion; z and the semantic channels are untouched.
  for (long f = 0; f < 2; ++f) {
    for (long i = 0; i < 5; ++i) {
      const Eigen::Vector3d p(f0[f][0][i].item<double>(), f0[f][1][i].item<double>(),
                              f0[f][2][i].item<double>());
      const Eigen::Vector3d q = motion * p;
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(fields[f][k][i].item<double>(), q[k], 1e-6);
      for (int k = 3; k < 5; ++k)
        EXPECT_EQ(fields[f][k][i].item<float>(), f0[f][k][i].item<float>());
    }
  }
  // Every target moved by the same motion (so its pose relative to the scene is unchanged),
  // the 6-D rotation stays orthonormal, the gripper width is untouched.
  for (long r = 0; r < 3; ++r) {
    for (int arm = 0; arm < 2; ++arm) {
      const Eigen::Isometry3d want = motion * target_of(a0, r, arm);
      const Eigen::Isometry3d got = target_of(actions, r, arm);
      EXPECT_LT((got.translation() - want.translation()).norm(), 1e-6);
      EXPECT_LT((got.linear() - want.linear()).norm(), 1e-5);
      EXPECT_EQ(actions[r][arm * 10 + 9].item<float>(), a0[r][arm * 10 + 9].item<float>());
    }
  }
}

TEST(SceneAugmentation, DrawsStayInsideTheirBoundsAndCoverBothSigns) {
  const std::array<std::uint32_t, 3> lo = {0u, 0u, 0u}, hi = {~0u, ~0u, ~0u};
  const auto a = draw_planar_motion(lo, 0.02, 0.1), b = draw_planar_motion(hi, 0.02, 0.1);
  EXPECT_LT(a.yaw, -0.0999);
  EXPECT_GE(a.yaw, -0.1);
  EXPECT_GT(b.yaw, 0.0999);
  EXPECT_LE(b.yaw, 0.1);
  EXPECT_LT(a.dx, -0.0199);
  EXPECT_GT(b.dy, 0.0199);
  const auto none = draw_planar_motion(hi, 0.0, 0.0);
  EXPECT_EQ(none.yaw, 0.0);
  EXPECT_EQ(none.dx, 0.0);
}

TEST(SceneAugmentation, ConfigRejectsNegativeOrHugeRanges) {
  TrainConfig c;
  c.augment_shift_m = -0.01;
  EXPECT_THROW(c.validate(), InitError);
  c.augment_shift_m = 0.02;
  c.augment_yaw_deg = 200;
  EXPECT_THROW(c.validate(), InitError);
  c.augment_yaw_deg = 5;
  EXPECT_NO_THROW(c.validate());
}

}  // namespace
}  // namespace gendp::train
