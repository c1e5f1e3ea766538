// kernels/image_resize: the antialiased resampler's taps by hand, the planned path against
// the reference, constants, row ranges, and argument errors. (F.interpolate antialias
// parity: tests/torch/dinov2_parity_test.cpp.)
#include "kernels/image_resize.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "tests/support/test_data.h"

namespace gendp::kernels {
namespace {

struct Plan {
  std::vector<std::int32_t> start, count;
  std::vector<float> w;
  ResampleAxis axis;
  Plan(std::size_t in, std::size_t out, ResampleFilter f) : start(out), count(out) {
    const std::size_t taps = resample_max_taps(in, out, f);
    w.resize(out * taps);
    EXPECT_TRUE(resample_axis_plan(in, out, f, taps, start.data(), count.data(), w.data()));
    axis = {in, out, taps, start.data(), count.data(), w.data()};
  }
};

TEST(ImageResize, TriangleUpsampleIsBilinearWithEdgeClamp) {
  // 2 -> 4: centres 0.25, 0.75, 1.25, 1.75 -> [x0, .75x0 + .25x1, .25x0 + .75x1, x1].
  Plan p(2, 4, ResampleFilter::kTriangle);
  EXPECT_EQ(p.axis.max_taps, 2u);
  EXPECT_EQ(p.count[0], 1);
  EXPECT_FLOAT_EQ(p.w[0], 1.0f);
  EXPECT_EQ(p.start[1], 0);
  EXPECT_FLOAT_EQ(p.w[2], 0.75f);
  EXPECT_FLOAT_EQ(p.w[3], 0.25f);
  EXPECT_FLOAT_EQ(p.w[4], 0.25f);
  EXPECT_FLOAT_EQ(p.w[5], 0.75f);
  EXPECT_EQ(p.count[3], 1);
  EXPECT_EQ(p.start[3], 1);
}

TEST(ImageResize, TriangleDownsampleByTwoAveragesWithWidenedWindow) {
  // 4 -> 2, scale 2: support 2, centre 1 -> taps 0..2 with weights (1 - |j + .5 - 1| / 2)
  // = .75, .75, .25 normalised -> .42857, .42857, .14286.
  Plan p(4, 2, ResampleFilter::kTriangle);
  EXPECT_EQ(p.start[0], 0);
  EXPECT_EQ(p.count[0], 3);
  EXPECT_NEAR(p.w[0], 0.75 / 1.75, 1e-7);
  EXPECT_NEAR(p.w[1], 0.75 / 1.75, 1e-7);
  EXPECT_NEAR(p.w[2], 0.25 / 1.75, 1e-7);
}

TEST(ImageResize, PlannedPathMatchesReference) {
  std::mt19937 rng(7);
  struct Case {
    ResampleFilter f;
    std::size_t c, ih, iw, oh, ow;
  } cases[] = {{ResampleFilter::kTriangle, 3, 24, 32, 34, 45},
               {ResampleFilter::kTriangle, 3, 50, 40, 13, 9},
               {ResampleFilter::kCubic, 8, 37, 37, 24, 32},
               {ResampleFilter::kCubic, 2, 37, 37, 50, 60},
               {ResampleFilter::kCubic, 1, 1, 1, 3, 2}};
  for (const Case& c : cases) {
    const auto src = test::random_vector(c.c * c.ih * c.iw, rng);
    Plan py(c.ih, c.oh, c.f), px(c.iw, c.ow, c.f);
    std::vector<float> tmp(resample_aa_tmp_floats(c.ih, c.ow, c.c)), a(c.c * c.oh * c.ow),
        b(a.size()), rows(a.size());
    ASSERT_TRUE(resample_aa(py.axis, px.axis, c.c, src.data(), tmp.data(), a.data()));
    ASSERT_TRUE(resample_aa_ref(c.f, c.c, c.ih, c.iw, src.data(), c.oh, c.ow, b.data()));
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 2e-6f) << i;
    // Two row ranges give the same rows as one call.
    const std::size_t mid = c.oh / 2;
    ASSERT_TRUE(
        resample_aa_rows(py.axis, px.axis, c.c, src.data(), tmp.data(), rows.data(), 0, mid));
    ASSERT_TRUE(
        resample_aa_rows(py.axis, px.axis, c.c, src.data(), tmp.data(), rows.data(), mid, c.oh));
    EXPECT_EQ(rows, a);
    std::vector<float> k(src.size(), -2.5f);
    ASSERT_TRUE(resample_aa(py.axis, px.axis, c.c, k.data(), tmp.data(), a.data()));
    for (float v : a) EXPECT_NEAR(v, -2.5f, 1e-5f);
  }
}

TEST(ImageResize, RejectsBadArguments) {
  Plan p(4, 2, ResampleFilter::kCubic);
  float src[16] = {}, tmp[16], dst[4] = {9, 9, 9, 9};
  EXPECT_FALSE(resample_aa(p.axis, p.axis, 0, src, tmp, dst));
  EXPECT_FALSE(resample_aa(p.axis, p.axis, 1, nullptr, tmp, dst));
  EXPECT_FALSE(resample_aa_rows(p.axis, p.axis, 1, src, tmp, dst, 1, 3));
  ResampleAxis empty;
  EXPECT_FALSE(resample_aa(empty, p.axis, 1, src, tmp, dst));
  EXPECT_FALSE(resample_aa_ref(ResampleFilter::kCubic, 1, 0, 4, src, 2, 2, dst));
  std::int32_t s[2], c[2];
  float w[2];
  EXPECT_FALSE(resample_axis_plan(4, 2, ResampleFilter::kCubic, 1, s, c, w));  // too few taps
  EXPECT_EQ(dst[0], 9.0f);
  EXPECT_EQ(resample_max_taps(0, 3, ResampleFilter::kTriangle), 0u);
}

TEST(ImageResize, RoundToU8) {
  EXPECT_EQ(round_to_u8(0.49f), 0.0f);
  EXPECT_EQ(round_to_u8(0.5f), 1.0f);  // half up, as PIL's fixed-point rounding
  EXPECT_EQ(round_to_u8(254.6f), 255.0f);
  EXPECT_EQ(round_to_u8(300.0f), 255.0f);
  EXPECT_EQ(round_to_u8(-3.0f), 0.0f);
  EXPECT_EQ(round_to_u8(NAN), 0.0f);
}

}  // namespace
}  // namespace gendp::kernels
