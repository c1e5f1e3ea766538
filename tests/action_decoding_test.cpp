#include "core/action_decoding.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace gendp {
namespace {

// A rotation about a unit axis by an angle (Rodrigues), row-major.
void axis_angle(const double axis[3], double angle, double r[9]) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  const double x = axis[0], y = axis[1], z = axis[2];
  const double m[9] = {t * x * x + c,     t * x * y - s * z, t * x * z + s * y,
                       t * x * y + s * z, t * y * y + c,     t * y * z - s * x,
                       t * x * z - s * y, t * y * z + s * x, t * z * z + c};
  for (int i = 0; i < 9; ++i) r[i] = m[i];
}

TEST(ActionDecoding, ExactColumnsGiveTheRotationBack) {
  const double n = std::sqrt(1.0 + 4.0 + 9.0);
  const double axis[3] = {1 / n, 2 / n, 3 / n};
  double r[9];
  axis_angle(axis, 0.7, r);
  // The block holds the first two columns of R, scaled (Gram-Schmidt must undo scale).
  std::vector<float> block{0.1f,
                           -0.2f,
                           0.3f,
                           static_cast<float>(2 * r[0]),
                           static_cast<float>(2 * r[3]),
                           static_cast<float>(2 * r[6]),
                           static_cast<float>(r[1]),
                           static_cast<float>(r[4]),
                           static_cast<float>(r[7]),
                           0.04f};
  ArmAction a;
  ASSERT_TRUE(decode_arm_action(block, a));
  EXPECT_EQ(a.xyz[0], 0.1f);
  EXPECT_EQ(a.xyz[2], 0.3f);
  EXPECT_EQ(a.gripper, 0.04f);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(a.rotation[i], r[i], 2e-7) << i;
}

TEST(ActionDecoding, ArbitrarySixVectorBecomesARotation) {
  std::vector<float> block{0, 0, 0, 0.3f, -1.2f, 0.5f, 0.9f, 0.1f, -0.4f, 1};
  ArmAction a;
  ASSERT_TRUE(decode_arm_action(block, a));
  const float* m = a.rotation;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double dot = 0;
      for (int k = 0; k < 3; ++k) dot += double(m[3 * k + i]) * m[3 * k + j];
      EXPECT_NEAR(dot, i == j ? 1.0 : 0.0, 1e-6) << i << j;
    }
  }
  const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                     m[2] * (m[3] * m[7] - m[4] * m[6]);
  EXPECT_NEAR(det, 1.0, 1e-6);
  // b1 is the normalised first column.
  const double n1 = std::sqrt(0.09 + 1.44 + 0.25);
  EXPECT_NEAR(m[0], 0.3 / n1, 1e-6);
  EXPECT_NEAR(m[3], -1.2 / n1, 1e-6);
}

TEST(ActionDecoding, TwoArmsAndBadInput) {
  std::vector<float> two(20, 0.0f);
  two[3] = two[7] = 1.0f;          // arm 0: identity columns
  two[13] = 1.0f, two[17] = 1.0f;  // arm 1 too
  two[10] = 5.0f;                  // arm 1 x
  std::vector<ArmAction> out(2);
  ASSERT_TRUE(decode_actions(two, 2, out));
  EXPECT_EQ(out[1].xyz[0], 5.0f);
  EXPECT_FLOAT_EQ(out[1].rotation[0], 1.0f);
  std::vector<ArmAction> wrong(3);
  EXPECT_FALSE(decode_actions(two, 2, wrong));
  EXPECT_FALSE(decode_actions(std::span<const float>(two).first(15), 1, out));
  two[5] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(decode_actions(two, 2, out));
}

}  // namespace
}  // namespace gendp
