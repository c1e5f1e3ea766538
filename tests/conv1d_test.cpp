#include "kernels/conv1d.h"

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

// conv1d and conv1d_ref each sum Cin·K products plus the bias in float, in different orders:
// both are within γ_{CinK+1}·(Σ|w x| + |b|) of the exact value, so they differ by at most
// twice that (γ_n ≈ n·2^-24). The bound is evaluated per output with the reference on |.|.
void expect_matches_ref(const Conv1dShape& s, std::mt19937& rng, bool with_bias) {
  const std::size_t lout = conv1d_out_length(s);
  const auto x = random_vector(s.in_channels * s.length, rng);
  const auto w = random_vector(s.out_channels * s.in_channels * s.kernel, rng);
  const auto b = random_vector(s.out_channels, rng);
  const float* bias = with_bias ? b.data() : nullptr;
  std::vector<float> y_ref(s.out_channels * lout), y(s.out_channels * lout, 99.0f),
      bound(s.out_channels * lout);
  ASSERT_TRUE(conv1d_ref(s, x.data(), w.data(), bias, y_ref.data()));
  const auto ax = abs_of(x), aw = abs_of(w), ab = abs_of(b);
  ASSERT_TRUE(conv1d_ref(s, ax.data(), aw.data(), with_bias ? ab.data() : nullptr, bound.data()));
  std::vector<float> scratch(conv1d_scratch_floats(s));
  ASSERT_TRUE(conv1d(s, x.data(), w.data(), bias, y.data(), scratch));
  const double gamma =
      2.0 * static_cast<double>(s.in_channels * s.kernel + 2) * std::ldexp(1.0, -24);
  for (std::size_t i = 0; i < y.size(); ++i) {
    ASSERT_NEAR(y[i], y_ref[i], gamma * bound[i] + 1e-30)
        << "Cin=" << s.in_channels << " Cout=" << s.out_channels << " L=" << s.length
        << " K=" << s.kernel << " stride=" << s.stride << " pad=" << s.padding << " at " << i;
  }
}

TEST(Conv1dRef, SamePaddingWorkedByHand) {
  // x = [1 2 3 4], w = [1 0 -1], pad 1: y[o] = x[o-1] - x[o+1] (+ 0.5 bias).
  const float x[] = {1, 2, 3, 4};
  const float w[] = {1, 0, -1};
  const float b[] = {0.5f};
  float y[4];
  const Conv1dShape s = conv1d_same_shape(1, 1, 4, 3);
  ASSERT_EQ(conv1d_out_length(s), 4u);
  ASSERT_TRUE(conv1d_ref(s, x, w, b, y));
  EXPECT_EQ(y[0], -1.5f);  // 0 - 2 + 0.5
  EXPECT_EQ(y[1], -1.5f);  // 1 - 3 + 0.5
  EXPECT_EQ(y[2], -1.5f);  // 2 - 4 + 0.5
  EXPECT_EQ(y[3], 3.5f);   // 3 - 0 + 0.5
}

TEST(Conv1dRef, TwoChannelsTwoOutputsByHand) {
  // Cin 2, Cout 2, K 1 (a 1×1 conv is a per-position matrix product).
  const float x[] = {1, 2, 3, 10, 20, 30};  // channel 0: 1 2 3; channel 1: 10 20 30
  const float w[] = {1, 1, 2, -1};          // out0 = x0 + x1, out1 = 2 x0 - x1
  float y[6];
  ASSERT_TRUE(conv1d_ref(conv1x1_shape(2, 2, 3), x, w, nullptr, y));
  const float expected[] = {11, 22, 33, -8, -16, -24};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(y[i], expected[i]) << i;
}

TEST(Conv1dRef, DownsampleWorkedByHand) {
  // x = [1 2 3 4 5], w = [1 1 1], stride 2, pad 1: windows [0 1 2], [2 3 4], [4 5 0].
  const float x[] = {1, 2, 3, 4, 5};
  const float w[] = {1, 1, 1};
  const Conv1dShape s = conv1d_downsample_shape(1, 5);
  ASSERT_EQ(conv1d_out_length(s), 3u);
  float y[3];
  ASSERT_TRUE(conv1d_ref(s, x, w, nullptr, y));
  EXPECT_EQ(y[0], 3.0f);
  EXPECT_EQ(y[1], 9.0f);
  EXPECT_EQ(y[2], 9.0f);
  // Lout = ceil(L / 2) for Downsample1d.
  for (std::size_t l = 1; l < 40; ++l) {
    EXPECT_EQ(conv1d_out_length(conv1d_downsample_shape(4, l)), (l + 1) / 2) << l;
  }
}

TEST(Conv1d, MatchesReferenceOnAwkwardSizes) {
  std::mt19937 rng(11);
  const std::size_t sizes[] = {1, 7, 17, 33, 100};
  for (std::size_t cin : sizes) {
    for (std::size_t cout : sizes) {
      for (std::size_t l : sizes) {
        expect_matches_ref(conv1d_same_shape(cin, cout, l, 5), rng, (cin + l) % 2 == 0);
        expect_matches_ref(conv1d_same_shape(cin, cout, l, 3), rng, true);
        expect_matches_ref(conv1d_downsample_shape(cin, l), rng, true);
        expect_matches_ref(conv1x1_shape(cin, cout, l), rng, cout % 2 == 1);
      }
    }
  }
}

TEST(Conv1d, MatchesReferenceOnRuntimeShapes) {
  std::mt19937 rng(12);
  // Diffusion Policy's ConditionalUnet1D at horizon 16: down path 256/512/1024 channels.
  expect_matches_ref(conv1d_same_shape(256, 256, 16, 5), rng, true);
  expect_matches_ref(conv1d_same_shape(512, 512, 8, 5), rng, true);
  expect_matches_ref(conv1d_same_shape(1024, 1024, 4, 5), rng, true);
  expect_matches_ref(conv1d_same_shape(10, 256, 16, 5), rng, true);  // input projection
  expect_matches_ref(conv1d_downsample_shape(256, 16), rng, true);
  expect_matches_ref(conv1x1_shape(256, 512, 8), rng, true);
  expect_matches_ref(conv1x1_shape(64, 64, 200), rng, true);         // long L: direct GEMM on x
  expect_matches_ref(conv1d_same_shape(32, 48, 100, 5), rng, true);  // long L: packed path
}

TEST(Conv1d, GeneralStridesPaddingsAndEvenKernels) {
  std::mt19937 rng(13);
  for (std::size_t k = 1; k <= 6; ++k) {
    for (std::size_t stride = 1; stride <= 3; ++stride) {
      for (std::size_t pad = 0; pad <= k + 1; ++pad) {
        for (std::size_t l : {1u, 2u, 5u, 40u}) {
          const Conv1dShape s{3, 4, l, k, stride, pad};
          if (conv1d_out_length(s) == 0) continue;
          expect_matches_ref(s, rng, (k + pad) % 2 == 0);
        }
      }
    }
  }
  // Even K with padding K/2 is PyTorch's padding=K//2: Lout = L + 1.
  EXPECT_EQ(conv1d_out_length(conv1d_same_shape(2, 2, 16, 4)), 17u);
}

TEST(Conv1d, EdgeCases) {
  std::vector<float> scratch(1024);
  const float x[4] = {1, 2, 3, 4}, w[8] = {1, 1, 1, 1, 1, 1, 1, 1}, b[2] = {5, 6};
  float y[8];
  // Invalid: kernel 0 or stride 0.
  EXPECT_FALSE(conv1d_ref({1, 1, 4, 0, 1, 0}, x, w, nullptr, y));
  EXPECT_FALSE(conv1d({1, 1, 4, 3, 0, 1}, x, w, nullptr, y, scratch));
  EXPECT_EQ(conv1d_out_length({1, 1, 4, 3, 0, 1}), 0u);
  // No output: L == 0, L + 2 pad < K, Cout == 0 -- no-op, nothing read or written.
  EXPECT_TRUE(conv1d({1, 1, 0, 3, 1, 1}, nullptr, nullptr, nullptr, nullptr, {}));
  EXPECT_TRUE(conv1d({1, 1, 2, 5, 1, 1}, nullptr, nullptr, nullptr, nullptr, {}));
  EXPECT_TRUE(conv1d({1, 0, 4, 3, 1, 1}, nullptr, nullptr, nullptr, nullptr, {}));
  EXPECT_EQ(conv1d_scratch_floats({1, 1, 2, 5, 1, 1}), 0u);
  // Cin == 0: y = bias, or 0.
  const Conv1dShape empty_in{0, 2, 4, 3, 1, 1};
  ASSERT_LE(conv1d_scratch_floats(empty_in), scratch.size());
  ASSERT_TRUE(conv1d(empty_in, x, w, b, y, scratch));
  for (int i = 0; i < 8; ++i) EXPECT_EQ(y[i], i < 4 ? 5.0f : 6.0f);
  ASSERT_TRUE(conv1d(empty_in, x, w, nullptr, y, scratch));
  for (float v : y) EXPECT_EQ(v, 0.0f);
  ASSERT_TRUE(conv1d_ref(empty_in, x, w, b, y));
  EXPECT_EQ(y[7], 6.0f);
  // Padding larger than K: the outer outputs see only padding, y = bias.
  const Conv1dShape wide{1, 1, 2, 1, 1, 2};  // Lout = 2 + 4 - 1 + 1 = 6
  ASSERT_EQ(conv1d_out_length(wide), 6u);
  float yw[6];
  ASSERT_TRUE(conv1d(wide, x, w, b, yw, scratch));
  const float expected[] = {5, 5, 6, 7, 5, 5};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(yw[i], expected[i]) << i;
  // Too little scratch: false, y untouched.
  const Conv1dShape s = conv1d_same_shape(1, 1, 4, 3);
  for (float& v : y) v = -1.0f;
  EXPECT_FALSE(
      conv1d(s, x, w, nullptr, y, std::span<float>(scratch.data(), conv1d_scratch_floats(s) - 1)));
  for (float v : y) EXPECT_EQ(v, -1.0f);
}

TEST(Conv1d, AllocatesNothing) {
  std::mt19937 rng(14);
  const Conv1dShape shapes[] = {conv1d_same_shape(64, 64, 16, 5), conv1d_downsample_shape(64, 16),
                                conv1x1_shape(64, 32, 100), conv1d_same_shape(8, 8, 50, 3)};
  std::size_t need = 0;
  for (const auto& s : shapes) need = std::max(need, conv1d_scratch_floats(s));
  std::vector<float> scratch(need);
  const auto x = random_vector(64 * 100, rng), w = random_vector(64 * 64 * 5, rng),
             b = random_vector(64, rng);
  std::vector<float> y(64 * 100);
  test::AllocCounter counter;
  for (int i = 0; i < 100; ++i) {
    for (const auto& s : shapes) conv1d(s, x.data(), w.data(), b.data(), y.data(), scratch);
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
