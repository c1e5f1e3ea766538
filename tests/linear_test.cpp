#include "kernels/linear.h"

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

// Same argument as the GEMM test: two float sums of `in` products plus the bias in
// different orders differ by at most 2·γ_{in+1}·(Σ|x w| + |b|), evaluated per output.
void expect_matches_ref(std::size_t rows, std::size_t in, std::size_t out, bool with_bias,
                        std::mt19937& rng) {
  const auto x = random_vector(rows * in, rng), w = random_vector(out * in, rng),
             b = random_vector(out, rng);
  const float* bias = with_bias ? b.data() : nullptr;
  std::vector<float> y_ref(rows * out), y(rows * out, 99.0f), bound(rows * out);
  ASSERT_TRUE(linear_ref(rows, in, out, x.data(), w.data(), bias, y_ref.data()));
  const auto ax = abs_of(x), aw = abs_of(w), ab = abs_of(b);
  linear_ref(rows, in, out, ax.data(), aw.data(), with_bias ? ab.data() : nullptr, bound.data());
  std::vector<float> scratch(linear_scratch_floats(rows, in, out));
  ASSERT_TRUE(linear(rows, in, out, x.data(), w.data(), bias, y.data(), scratch));
  const double gamma = 2.0 * static_cast<double>(in + 2) * std::ldexp(1.0, -24);
  for (std::size_t i = 0; i < y.size(); ++i) {
    ASSERT_NEAR(y[i], y_ref[i], gamma * bound[i] + 1e-30)
        << "T=" << rows << " in=" << in << " out=" << out << " at " << i;
  }
}

TEST(LinearRef, HandComputed) {
  // x = [1 2; 3 4], W = [1 0; 0 1; 1 1] (out 3 × in 2), b = [0.5 0 -1]
  const float x[] = {1, 2, 3, 4}, w[] = {1, 0, 0, 1, 1, 1}, b[] = {0.5f, 0, -1};
  float y[6];
  ASSERT_TRUE(linear_ref(2, 2, 3, x, w, b, y));
  const float expected[] = {1.5f, 2, 2, 3.5f, 4, 6};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(y[i], expected[i]) << i;
}

TEST(Linear, MatchesReferenceOnAwkwardSizes) {
  std::mt19937 rng(51);
  const std::size_t sizes[] = {1, 7, 17, 33, 100};
  for (std::size_t rows : sizes) {
    for (std::size_t in : sizes) {
      for (std::size_t out : sizes) expect_matches_ref(rows, in, out, (rows + out) % 2, rng);
    }
  }
}

TEST(Linear, MatchesReferenceOnRuntimeShapes) {
  std::mt19937 rng(52);
  expect_matches_ref(1, 256, 1024, true, rng);  // diffusion-step MLP
  expect_matches_ref(1, 1024, 256, true, rng);
  expect_matches_ref(2, 512, 2048, true, rng);    // FiLM conditioning
  expect_matches_ref(257, 384, 1152, true, rng);  // DINOv2-S qkv over 257 tokens
  expect_matches_ref(64, 384, 384, false, rng);
}

TEST(Linear, EdgeCases) {
  const float x[4] = {1, 2, 3, 4}, w[4] = {1, 1, 1, 1}, b[2] = {3, 4};
  float y[4] = {9, 9, 9, 9};
  EXPECT_TRUE(linear(0, 2, 2, nullptr, nullptr, nullptr, nullptr, {}));
  EXPECT_TRUE(linear(2, 2, 0, nullptr, nullptr, nullptr, nullptr, {}));
  // in == 0: y = b, or 0.
  ASSERT_TRUE(linear(2, 0, 2, x, w, b, y, {}));
  EXPECT_EQ(y[0], 3.0f);
  EXPECT_EQ(y[3], 4.0f);
  ASSERT_TRUE(linear(2, 0, 2, x, w, nullptr, y, {}));
  for (float v : y) EXPECT_EQ(v, 0.0f);
  ASSERT_TRUE(linear_ref(2, 0, 2, x, w, b, y));
  EXPECT_EQ(y[1], 4.0f);
  // Too little scratch for the packed path: false, y untouched.
  const std::size_t rows = 64, in = 64, out = 64;
  std::vector<float> big(rows * in), yy(rows * out, 5.0f);
  std::vector<float> scratch(linear_scratch_floats(rows, in, out) - 1);
  EXPECT_FALSE(linear(rows, in, out, big.data(), big.data(), nullptr, yy.data(), scratch));
  for (float v : yy) EXPECT_EQ(v, 5.0f);
}

TEST(Linear, AllocatesNothing) {
  std::mt19937 rng(53);
  const auto x = random_vector(64 * 256, rng), w = random_vector(256 * 256, rng),
             b = random_vector(256, rng);
  std::vector<float> y(64 * 256), scratch(linear_scratch_floats(64, 256, 256));
  test::AllocCounter counter;
  for (int i = 0; i < 100; ++i) {
    linear(1, 256, 256, x.data(), w.data(), b.data(), y.data(), scratch);
    linear(64, 256, 256, x.data(), w.data(), b.data(), y.data(), scratch);
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
