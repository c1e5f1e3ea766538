// kernels/bicubic_resize: hand-computed weights, the optimised path against the reference,
// identity and constant images, argument errors. (F.interpolate parity:
// tests/torch/dinov2_parity_test.cpp.)
#include "kernels/bicubic_resize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "tests/support/test_data.h"

namespace gendp::kernels {
namespace {

TEST(BicubicResize, KeysWeightsWithTorchCoefficient) {
  float w[4];
  bicubic_weights(0.5f, kBicubicA, w);  // c2(1.5), c1(0.5), c1(0.5), c2(1.5) with A = -0.75
  EXPECT_FLOAT_EQ(w[0], -0.09375f);
  EXPECT_FLOAT_EQ(w[1], 0.59375f);
  EXPECT_FLOAT_EQ(w[2], 0.59375f);
  EXPECT_FLOAT_EQ(w[3], -0.09375f);
  bicubic_weights(0.0f, kBicubicA, w);
  EXPECT_EQ(w[0], 0.0f);
  EXPECT_EQ(w[1], 1.0f);
  EXPECT_EQ(w[2], 0.0f);
  EXPECT_EQ(w[3], 0.0f);
  for (float t : {0.1f, 0.37f, 0.9f}) {
    bicubic_weights(t, kBicubicA, w);
    EXPECT_NEAR(w[0] + w[1] + w[2] + w[3], 1.0f, 1e-6f);
  }
}

TEST(BicubicResize, OneDimensionalUpsampleByHand) {
  // in = [0, 1, 2, 3] -> out of 8, scale 0.5. Output 3 sits at s = 0.5·3.5 - 0.5 = 1.25: taps
  // 0..3, t = 0.25, weights (A = -0.75, by hand) c2(1.25) = -0.10546875, c1(0.25) =
  // 0.87890625, c1(0.75) = 0.26171875, c2(1.75) = -0.03515625, so the value is
  // 0.87890625 + 2·0.26171875 - 3·0.03515625 = 1.296875 (A = -0.75 does not reproduce a
  // ramp exactly; only A = -0.5 would). Output 4 (t = 0.75) mirrors it: 1.703125.
  const float src[4] = {0.0f, 1.0f, 2.0f, 3.0f};
  float dst[8], ref[8];
  ASSERT_TRUE(bicubic_resize(1, 1, 4, src, 1, 8, 1.0f, 0.5f, dst));
  ASSERT_TRUE(bicubic_resize_ref(1, 1, 4, src, 1, 8, 1.0f, 0.5f, ref));
  EXPECT_NEAR(dst[3], 1.296875f, 1e-6f);
  EXPECT_NEAR(dst[4], 1.703125f, 1e-6f);
  // Output 0: s = -0.25, floor -1, t = 0.75, taps -2..1 clamped to 0,0,0,1:
  // w = c2(1.75), c1(0.75), c1(0.25), c2(1.25).
  EXPECT_NEAR(dst[0], 1.0f * -0.10546875f, 1e-6f);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(dst[i], ref[i], 1e-6f) << i;
}

TEST(BicubicResize, OptimisedMatchesReferenceAndKeepsConstants) {
  std::mt19937 rng(3);
  struct Case {
    std::size_t c, ih, iw, oh, ow;
  } cases[] = {{16, 37, 37, 24, 32}, {3, 5, 7, 11, 2}, {1, 1, 1, 3, 4}, {7, 37, 37, 37, 37}};
  for (const Case& c : cases) {
    const auto src = test::random_vector(c.c * c.ih * c.iw, rng);
    std::vector<float> a(c.c * c.oh * c.ow), b(a.size());
    const float sh = bicubic_scale(c.ih, c.oh), sw = bicubic_scale(c.iw, c.ow);
    ASSERT_TRUE(bicubic_resize(c.c, c.ih, c.iw, src.data(), c.oh, c.ow, sh, sw, a.data()));
    ASSERT_TRUE(bicubic_resize_ref(c.c, c.ih, c.iw, src.data(), c.oh, c.ow, sh, sw, b.data()));
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-5f) << i;
    if (c.ih == c.oh && c.iw == c.ow) {
      for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], src[i]) << "identity " << i;
    }
    std::vector<float> k(src.size(), 0.75f);
    ASSERT_TRUE(bicubic_resize(c.c, c.ih, c.iw, k.data(), c.oh, c.ow, sh, sw, a.data()));
    for (float v : a) EXPECT_NEAR(v, 0.75f, 1e-6f);
  }
}

TEST(BicubicResize, RejectsBadArguments) {
  float s[4] = {}, d[4] = {1, 2, 3, 4};
  EXPECT_FALSE(bicubic_resize(0, 2, 2, s, 2, 2, 1.0f, 1.0f, d));
  EXPECT_FALSE(bicubic_resize(1, 2, 2, nullptr, 2, 2, 1.0f, 1.0f, d));
  EXPECT_FALSE(bicubic_resize(1, 2, 2, s, 0, 2, 1.0f, 1.0f, d));
  EXPECT_FALSE(bicubic_resize(1, 2, 2, s, 2, 2, 0.0f, 1.0f, d));
  EXPECT_FALSE(bicubic_resize_ref(1, 2, 2, s, 2, 2, 1.0f, NAN, d));
  EXPECT_EQ(d[0], 1.0f);  // untouched
}

}  // namespace
}  // namespace gendp::kernels
