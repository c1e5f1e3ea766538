#include "kernels/conv_transpose1d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "tests/support/alloc_counter.h"
#include "tests/support/test_data.h"

namespace gendp::kernels {
namespace {

using test::abs_of;
using test::random_vector;

// Each output is a float sum of at most Cin·ceil(K/stride) products plus the bias; the two
// versions group the additions differently (GEMM over Cin, then col2im over taps), so they
// differ by at most 2·γ_{Cin·K+2}·(Σ|w x| + |b|), evaluated per output on |.|.
void expect_matches_ref(const ConvTranspose1dShape& s, std::mt19937& rng, bool with_bias) {
  const std::size_t lout = conv_transpose1d_out_length(s);
  const auto x = random_vector(s.in_channels * s.length, rng);
  const auto w = random_vector(s.in_channels * s.out_channels * s.kernel, rng);
  const auto b = random_vector(s.out_channels, rng);
  const float* bias = with_bias ? b.data() : nullptr;
  std::vector<float> y_ref(s.out_channels * lout), y(s.out_channels * lout, 99.0f),
      bound(s.out_channels * lout);
  ASSERT_TRUE(conv_transpose1d_ref(s, x.data(), w.data(), bias, y_ref.data()));
  const auto ax = abs_of(x), aw = abs_of(w), ab = abs_of(b);
  ASSERT_TRUE(
      conv_transpose1d_ref(s, ax.data(), aw.data(), with_bias ? ab.data() : nullptr, bound.data()));
  std::vector<float> scratch(conv_transpose1d_scratch_floats(s));
  ASSERT_TRUE(conv_transpose1d(s, x.data(), w.data(), bias, y.data(), scratch));
  const double gamma =
      2.0 * static_cast<double>(s.in_channels * s.kernel + 3) * std::ldexp(1.0, -24);
  for (std::size_t i = 0; i < y.size(); ++i) {
    ASSERT_NEAR(y[i], y_ref[i], gamma * bound[i] + 1e-30)
        << "Cin=" << s.in_channels << " Cout=" << s.out_channels << " L=" << s.length
        << " K=" << s.kernel << " stride=" << s.stride << " pad=" << s.padding << " at " << i;
  }
}

TEST(ConvTranspose1dRef, UpsampleWorkedByHand) {
  // x = [1 2], w = [1 2 3 4], stride 2: l=0 writes 1 2 3 4 at 0..3, l=1 writes 2 4 6 8 at
  // 2..5; full = [1 2 5 8 6 8]; padding 1 crops one each side: [2 5 8 6].
  const float x[] = {1, 2};
  const float w[] = {1, 2, 3, 4};
  const float b[] = {0.25f};
  const ConvTranspose1dShape s = conv_transpose1d_upsample_shape(1, 2);
  ASSERT_EQ(conv_transpose1d_out_length(s), 4u);
  float y[4];
  ASSERT_TRUE(conv_transpose1d_ref(s, x, w, b, y));
  EXPECT_EQ(y[0], 2.25f);
  EXPECT_EQ(y[1], 5.25f);
  EXPECT_EQ(y[2], 8.25f);
  EXPECT_EQ(y[3], 6.25f);
  for (std::size_t l = 1; l < 40; ++l) {
    EXPECT_EQ(conv_transpose1d_out_length(conv_transpose1d_upsample_shape(3, l)), 2 * l);
  }
}

TEST(ConvTranspose1dRef, WeightLayoutIsCinCoutK) {
  // Cin 2, Cout 1, K 1, stride 1: y = w[0,0]·x0 + w[1,0]·x1.
  const float x[] = {1, 2, 10, 20};
  const float w[] = {3, -1};
  float y[2];
  ASSERT_TRUE(conv_transpose1d_ref({2, 1, 2, 1, 1, 0}, x, w, nullptr, y));
  EXPECT_EQ(y[0], -7.0f);
  EXPECT_EQ(y[1], -14.0f);
}

TEST(ConvTranspose1d, MatchesReferenceOnAwkwardSizes) {
  std::mt19937 rng(21);
  const std::size_t sizes[] = {1, 7, 17, 33, 100};
  for (std::size_t cin : sizes) {
    for (std::size_t cout : sizes) {
      for (std::size_t l : sizes) {
        expect_matches_ref({cin, cout, l, 4, 2, 1}, rng, (cin + l) % 2 == 0);
      }
    }
  }
}

TEST(ConvTranspose1d, MatchesReferenceOnRuntimeShapes) {
  std::mt19937 rng(22);
  // Diffusion Policy's up path: Upsample1d at 512 (L 4 -> 8) and 256 (L 8 -> 16) channels.
  expect_matches_ref(conv_transpose1d_upsample_shape(512, 4), rng, true);
  expect_matches_ref(conv_transpose1d_upsample_shape(256, 8), rng, true);
  expect_matches_ref(conv_transpose1d_upsample_shape(256, 16), rng, true);
  expect_matches_ref(conv_transpose1d_upsample_shape(64, 60), rng, true);  // packed GEMM path
}

TEST(ConvTranspose1d, GeneralKernelsStridesPaddings) {
  std::mt19937 rng(23);
  for (std::size_t k = 1; k <= 6; ++k) {
    for (std::size_t stride = 1; stride <= 3; ++stride) {
      for (std::size_t pad = 0; pad <= 4; ++pad) {
        for (std::size_t l : {1u, 2u, 3u, 19u}) {
          const ConvTranspose1dShape s{3, 2, l, k, stride, pad};
          if (conv_transpose1d_out_length(s) == 0) continue;
          expect_matches_ref(s, rng, pad % 2 == 0);
        }
      }
    }
  }
}

TEST(ConvTranspose1d, EdgeCases) {
  std::vector<float> scratch(1024);
  const float x[4] = {1, 2, 3, 4}, w[8] = {1, 1, 1, 1, 1, 1, 1, 1}, b[2] = {5, 6};
  float y[16];
  EXPECT_FALSE(conv_transpose1d_ref({1, 1, 2, 0, 1, 0}, x, w, nullptr, y));
  EXPECT_FALSE(conv_transpose1d({1, 1, 2, 4, 0, 1}, x, w, nullptr, y, scratch));
  // No output: L == 0; (L-1)·stride + K <= 2·pad; Cout == 0.
  EXPECT_EQ(conv_transpose1d_out_length({1, 1, 1, 2, 1, 1}), 0u);
  EXPECT_TRUE(conv_transpose1d({1, 1, 1, 2, 1, 1}, nullptr, nullptr, nullptr, nullptr, {}));
  EXPECT_TRUE(conv_transpose1d({1, 1, 0, 4, 2, 1}, nullptr, nullptr, nullptr, nullptr, {}));
  EXPECT_TRUE(conv_transpose1d({1, 0, 2, 4, 2, 1}, nullptr, nullptr, nullptr, nullptr, {}));
  // Cin == 0: y = bias, or 0.
  const ConvTranspose1dShape empty_in{0, 2, 2, 4, 2, 1};  // Lout 4
  ASSERT_LE(conv_transpose1d_scratch_floats(empty_in), scratch.size());
  ASSERT_TRUE(conv_transpose1d(empty_in, x, w, b, y, scratch));
  for (int i = 0; i < 8; ++i) EXPECT_EQ(y[i], i < 4 ? 5.0f : 6.0f);
  ASSERT_TRUE(conv_transpose1d(empty_in, x, w, nullptr, y, scratch));
  for (int i = 0; i < 8; ++i) EXPECT_EQ(y[i], 0.0f);
  // Padding so large that some taps land outside the output on both sides.
  const ConvTranspose1dShape cropped{1, 1, 1, 10, 1, 4};  // Lout 2: taps 4 and 5 only
  ASSERT_EQ(conv_transpose1d_out_length(cropped), 2u);
  const float w10[10] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  float yc[2];
  ASSERT_TRUE(conv_transpose1d(cropped, x, w10, nullptr, yc, scratch));
  EXPECT_EQ(yc[0], 4.0f);
  EXPECT_EQ(yc[1], 5.0f);
  // Too little scratch: false, y untouched.
  const auto s = conv_transpose1d_upsample_shape(1, 4);
  for (float& v : y) v = -1.0f;
  EXPECT_FALSE(
      conv_transpose1d(s, x, w, nullptr, y,
                       std::span<float>(scratch.data(), conv_transpose1d_scratch_floats(s) - 1)));
  for (float v : y) EXPECT_EQ(v, -1.0f);
}

TEST(ConvTranspose1d, AllocatesNothing) {
  std::mt19937 rng(24);
  const ConvTranspose1dShape shapes[] = {conv_transpose1d_upsample_shape(64, 8),
                                         conv_transpose1d_upsample_shape(32, 50)};
  std::size_t need = 0;
  for (const auto& s : shapes) need = std::max(need, conv_transpose1d_scratch_floats(s));
  std::vector<float> scratch(need);
  const auto x = random_vector(64 * 50, rng), w = random_vector(64 * 64 * 4, rng),
             b = random_vector(64, rng);
  std::vector<float> y(64 * 100);
  test::AllocCounter counter;
  for (int i = 0; i < 100; ++i) {
    for (const auto& s : shapes) {
      conv_transpose1d(s, x.data(), w.data(), b.data(), y.data(), scratch);
    }
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
