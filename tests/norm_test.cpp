#include "kernels/norm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "tests/support/alloc_counter.h"

namespace gendp::kernels {
namespace {

std::vector<float> random_vector(std::size_t n, std::mt19937& rng, float lo = -1.0f,
                                 float hi = 1.0f) {
  std::uniform_real_distribution<float> dist(lo, hi);
  std::vector<float> v(n);
  for (auto& x : v) x = dist(rng);
  return v;
}

// Tolerance: the optimised version accumulates mean and variance in float (64 partial sums,
// two passes) and the references in double; outputs are O(1)·|gamma| + |beta|. Measured max
// |Δ| is 2.4e-7 (~2 ulp of an O(1) output) for groups of 384..4096 values with mean ~ std;
// checked as 2e-6 at realistic sizes. Tiny groups (a few values) can have a std far below
// their magnitude; float rounding of x - mean then grows by the lever max|x|·rstd, so the
// awkward-size sweeps allow 2e-6 + 8·2^-24·lever·|gamma| (lever_tolerance below).
constexpr float kNormTol = 2e-6f;

float lever_tolerance(const float* x, std::size_t n, float eps, float gamma_abs) {
  double sum = 0, amax = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sum += x[i];
    amax = std::max(amax, std::fabs(double(x[i])));
  }
  const double mean = sum / n;
  double sq = 0;
  for (std::size_t i = 0; i < n; ++i) sq += (x[i] - mean) * (x[i] - mean);
  const double lever = (amax + std::fabs(mean)) / std::sqrt(sq / n + eps);
  return kNormTol + static_cast<float>(8.0 * std::ldexp(1.0, -24) * lever * gamma_abs);
}

TEST(GroupNormRef, KnownVector) {
  // One group of [1 2 3 4]: mean 2.5, biased var 1.25.
  const float x[] = {1, 2, 3, 4};
  float y[4];
  ASSERT_TRUE(group_norm_ref(1, 2, 2, x, nullptr, nullptr, y, 0.0f));
  const float r = 1.0f / std::sqrt(1.25f);
  EXPECT_FLOAT_EQ(y[0], -1.5f * r);
  EXPECT_FLOAT_EQ(y[1], -0.5f * r);
  EXPECT_FLOAT_EQ(y[2], 0.5f * r);
  EXPECT_FLOAT_EQ(y[3], 1.5f * r);
  // Two groups of one channel each; affine per channel; eps 1e-5 enters the variance.
  const float x2[] = {1, 3, 10, 30};  // group 0: [1 3] mean 2 var 1; group 1: [10 30] var 100
  const float gamma[] = {2, -1};
  const float beta[] = {0.5f, 1};
  ASSERT_TRUE(group_norm_ref(2, 2, 2, x2, gamma, beta, y));
  const double r0 = 1.0 / std::sqrt(1.0 + 1e-5), r1 = 1.0 / std::sqrt(100.0 + 1e-5);
  EXPECT_FLOAT_EQ(y[0], static_cast<float>(-1.0 * r0 * 2 + 0.5));
  EXPECT_FLOAT_EQ(y[1], static_cast<float>(1.0 * r0 * 2 + 0.5));
  EXPECT_FLOAT_EQ(y[2], static_cast<float>(-10.0 * r1 * -1 + 1));
  EXPECT_FLOAT_EQ(y[3], static_cast<float>(10.0 * r1 * -1 + 1));
}

TEST(LayerNormRef, KnownRows) {
  const float x[] = {1, 2, 3, 4, -2, -2, 2, 2};  // row 1: mean 0, var 4
  const float gamma[] = {1, 2, 3, 4};
  const float beta[] = {0, 0, 0, 1};
  float y[8];
  ASSERT_TRUE(layer_norm_ref(2, 4, x, gamma, beta, y, 0.0f));
  const float r = 1.0f / std::sqrt(1.25f);
  EXPECT_FLOAT_EQ(y[0], -1.5f * r);
  EXPECT_FLOAT_EQ(y[3], 1.5f * r * 4 + 1);
  EXPECT_FLOAT_EQ(y[4], -1.0f);
  EXPECT_FLOAT_EQ(y[5], -2.0f);
  EXPECT_FLOAT_EQ(y[6], 3.0f);
  EXPECT_FLOAT_EQ(y[7], 5.0f);
}

TEST(GroupNorm, MatchesReferenceOnAwkwardSizes) {
  std::mt19937 rng(31);
  const std::size_t lengths[] = {1, 7, 17, 33, 100};
  const std::size_t group_counts[] = {1, 2, 8, 32};
  for (std::size_t groups : group_counts) {
    for (std::size_t per_group : {1u, 3u, 8u}) {
      const std::size_t c = groups * per_group;
      for (std::size_t l : lengths) {
        const auto x = random_vector(c * l, rng, -2.0f, 3.0f);
        const auto gamma = random_vector(c, rng, 0.5f, 1.5f);
        const auto beta = random_vector(c, rng);
        for (int affine = 0; affine < 2; ++affine) {
          const float* g = affine ? gamma.data() : nullptr;
          const float* b = affine ? beta.data() : nullptr;
          std::vector<float> y_ref(c * l), y(c * l);
          ASSERT_TRUE(group_norm_ref(groups, c, l, x.data(), g, b, y_ref.data()));
          ASSERT_TRUE(group_norm(groups, c, l, x.data(), g, b, y.data()));
          const std::size_t n = per_group * l;
          for (std::size_t i = 0; i < y.size(); ++i) {
            const std::size_t group = i / n;
            const float tol = lever_tolerance(x.data() + group * n, n, kGroupNormEps,
                                              affine ? std::fabs(gamma[i / l]) : 1.0f);
            ASSERT_NEAR(y[i], y_ref[i], tol)
                << "G=" << groups << " C=" << c << " L=" << l << " i=" << i;
          }
          // In place gives the same bits as out of place.
          std::vector<float> inplace = x;
          ASSERT_TRUE(group_norm(groups, c, l, inplace.data(), g, b, inplace.data()));
          ASSERT_EQ(inplace, y);
        }
      }
    }
  }
}

TEST(GroupNorm, RuntimeShapeEightGroups) {
  std::mt19937 rng(32);
  const std::size_t c = 256, l = 16;
  const auto x = random_vector(c * l, rng, -3.0f, 5.0f);
  const auto gamma = random_vector(c, rng), beta = random_vector(c, rng);
  std::vector<float> y_ref(c * l), y(c * l);
  ASSERT_TRUE(group_norm_ref(8, c, l, x.data(), gamma.data(), beta.data(), y_ref.data()));
  ASSERT_TRUE(group_norm(8, c, l, x.data(), gamma.data(), beta.data(), y.data()));
  for (std::size_t i = 0; i < y.size(); ++i) ASSERT_NEAR(y[i], y_ref[i], kNormTol) << i;
}

TEST(LayerNorm, MatchesReferenceOnAwkwardSizes) {
  std::mt19937 rng(33);
  for (std::size_t rows : {1u, 7u, 17u}) {
    for (std::size_t dim : {1u, 7u, 17u, 33u, 100u, 384u}) {
      const auto x = random_vector(rows * dim, rng, -2.0f, 3.0f);
      const auto gamma = random_vector(dim, rng, 0.5f, 1.5f), beta = random_vector(dim, rng);
      for (float eps : {1e-5f, 1e-6f}) {
        for (int affine = 0; affine < 3; ++affine) {
          const float* g = affine >= 1 ? gamma.data() : nullptr;
          const float* b = affine == 2 ? beta.data() : nullptr;
          std::vector<float> y_ref(rows * dim), y(rows * dim);
          ASSERT_TRUE(layer_norm_ref(rows, dim, x.data(), g, b, y_ref.data(), eps));
          ASSERT_TRUE(layer_norm(rows, dim, x.data(), g, b, y.data(), eps));
          for (std::size_t i = 0; i < y.size(); ++i) {
            const float tol =
                lever_tolerance(x.data() + i / dim * dim, dim, eps, g ? std::fabs(g[i % dim]) : 1);
            ASSERT_NEAR(y[i], y_ref[i], tol) << "T=" << rows << " D=" << dim;
          }
          std::vector<float> inplace = x;
          ASSERT_TRUE(layer_norm(rows, dim, inplace.data(), g, b, inplace.data(), eps));
          ASSERT_EQ(inplace, y);
        }
      }
    }
  }
}

TEST(Norm, EdgeCases) {
  float x[6] = {1, 2, 3, 4, 5, 6}, y[6] = {9, 9, 9, 9, 9, 9};
  // Invalid group counts and eps: false, y untouched.
  EXPECT_FALSE(group_norm(0, 6, 1, x, nullptr, nullptr, y));
  EXPECT_FALSE(group_norm(4, 6, 1, x, nullptr, nullptr, y));
  EXPECT_FALSE(group_norm_ref(4, 6, 1, x, nullptr, nullptr, y));
  EXPECT_FALSE(group_norm(2, 6, 1, x, nullptr, nullptr, y, -1.0f));
  EXPECT_FALSE(layer_norm(1, 6, x, nullptr, nullptr, y, std::nanf("")));
  for (float v : y) EXPECT_EQ(v, 9.0f);
  // Zero sizes: no-op.
  EXPECT_TRUE(group_norm(2, 0, 5, nullptr, nullptr, nullptr, nullptr));
  EXPECT_TRUE(group_norm(2, 6, 0, nullptr, nullptr, nullptr, nullptr));
  EXPECT_TRUE(layer_norm(0, 6, nullptr, nullptr, nullptr, nullptr));
  EXPECT_TRUE(layer_norm(3, 0, nullptr, nullptr, nullptr, nullptr));
  // A constant group normalises to 0 (then + beta) thanks to eps.
  const float c[4] = {3, 3, 3, 3};
  const float beta[2] = {0.5f, -0.5f};
  float yc[4];
  ASSERT_TRUE(group_norm(1, 2, 2, c, nullptr, beta, yc));
  EXPECT_EQ(yc[0], 0.5f);
  EXPECT_EQ(yc[3], -0.5f);
  // ... and to NaN with eps 0 (0/0), like PyTorch.
  ASSERT_TRUE(layer_norm(1, 4, c, nullptr, nullptr, yc, 0.0f));
  EXPECT_TRUE(std::isnan(yc[0]));
  // A NaN poisons its own group only.
  float xn[4] = {1, std::numeric_limits<float>::quiet_NaN(), 3, 4};
  float yn[4];
  ASSERT_TRUE(group_norm(2, 2, 2, xn, nullptr, nullptr, yn));
  EXPECT_TRUE(std::isnan(yn[0]) && std::isnan(yn[1]));
  EXPECT_FALSE(std::isnan(yn[2]) || std::isnan(yn[3]));
}

TEST(Norm, AllocatesNothing) {
  std::mt19937 rng(34);
  const auto x = random_vector(256 * 16, rng), g = random_vector(384, rng),
             b = random_vector(384, rng);
  std::vector<float> y(256 * 16);
  test::AllocCounter counter;
  for (int i = 0; i < 200; ++i) {
    group_norm(8, 256, 16, x.data(), g.data(), b.data(), y.data());
    layer_norm(10, 384, x.data(), g.data(), b.data(), y.data(), 1e-6f);
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
