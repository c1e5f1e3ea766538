#include "kernels/activations.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "tests/support/alloc_counter.h"

namespace gendp::kernels {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
const float kNaN = std::numeric_limits<float>::quiet_NaN();

std::vector<float> random_vector(std::size_t n, std::mt19937& rng, float lo, float hi) {
  std::uniform_real_distribution<float> dist(lo, hi);
  std::vector<float> v(n);
  for (auto& x : v) x = dist(rng);
  return v;
}

// A dense sweep of [lo, hi] plus random values, in a length that is not a batch multiple.
std::vector<float> sweep(float lo, float hi, std::size_t n, std::mt19937& rng) {
  std::vector<float> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = lo + (hi - lo) * static_cast<float>(i) / (n - 1);
  auto r = random_vector(n / 3, rng, lo, hi);
  v.insert(v.end(), r.begin(), r.end());
  return v;
}

double gelu_exact(double x) {
  return 0.5 * x * (1.0 + std::erf(x / std::sqrt(2.0)));
}
double mish_exact(double x) {
  return x * std::tanh(x > 20 ? x : std::log1p(std::exp(x)));
}

using Fn = void (*)(const float*, float*, std::size_t);

// Runs opt and ref on the same input in every size from 0 to 40 (all tail lengths) and checks
// the in-place form gives identical bits to the out-of-place one.
void check_sizes_and_inplace(Fn opt, Fn ref, float tol_abs, float tol_rel, float lo, float hi) {
  std::mt19937 rng(41);
  for (std::size_t n = 0; n <= 40; ++n) {
    const auto x = random_vector(n, rng, lo, hi);
    std::vector<float> y(n), y_ref(n), inplace = x;
    opt(x.data(), y.data(), n);
    ref(x.data(), y_ref.data(), n);
    opt(inplace.data(), inplace.data(), n);
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_NEAR(y[i], y_ref[i], tol_abs + tol_rel * std::fabs(y_ref[i])) << "n=" << n;
      ASSERT_EQ(inplace[i], y[i]);
    }
  }
}

TEST(ActivationsRef, ClosedFormValues) {
  const float x[] = {-1.0f, 0.0f, 1.0f, 2.0f, 30.0f};
  float y[5];
  relu_ref(x, y, 5);
  EXPECT_EQ(y[0], 0.0f);
  EXPECT_EQ(y[2], 1.0f);
  EXPECT_EQ(y[4], 30.0f);
  mish_ref(x, y, 5);
  EXPECT_FLOAT_EQ(y[0], -0.30340147f);  // -tanh(ln(1 + 1/e))
  EXPECT_EQ(y[1], 0.0f);
  EXPECT_FLOAT_EQ(y[2], 0.86509839f);  // tanh(ln(1 + e))
  EXPECT_FLOAT_EQ(y[3], 1.94395896f);
  EXPECT_EQ(y[4], 30.0f);  // softplus threshold: x > 20 -> x · tanh(x) = x in float
  gelu_ref(x, y, 5);
  EXPECT_FLOAT_EQ(y[0], -0.15865525f);  // -Φ(-1)
  EXPECT_EQ(y[1], 0.0f);
  EXPECT_FLOAT_EQ(y[2], 0.84134475f);  // Φ(1)
  EXPECT_FLOAT_EQ(y[3], 1.95449974f);
  EXPECT_EQ(y[4], 30.0f);
  const float row[] = {1.0f, 2.0f, 3.0f, 1000.0f, 1000.0f};
  float s[5];
  softmax_rows_ref(1, 3, row, s);
  EXPECT_FLOAT_EQ(s[0], 0.09003057f);
  EXPECT_FLOAT_EQ(s[1], 0.24472847f);
  EXPECT_FLOAT_EQ(s[2], 0.66524096f);
  softmax_rows_ref(1, 2, row + 3, s);  // max-subtracted: no overflow
  EXPECT_EQ(s[0], 0.5f);
  EXPECT_EQ(s[1], 0.5f);
}

TEST(Relu, MatchesReferenceExactly) {
  check_sizes_and_inplace(relu, relu_ref, 0.0f, 0.0f, -2.0f, 2.0f);
  const float x[] = {kNaN, -0.0f, -kInf, kInf, -1e-40f};
  float y[5];
  relu(x, y, 5);
  EXPECT_TRUE(std::isnan(y[0]));
  EXPECT_EQ(y[1], 0.0f);
  EXPECT_FALSE(std::signbit(y[1]));
  EXPECT_EQ(y[2], 0.0f);
  EXPECT_EQ(y[3], kInf);
  EXPECT_EQ(y[4], 0.0f);
}

// mish: the SIMD form n/(n+2) and the reference tanh(log1p(exp(x))) are each a few ulps
// from the truth (xsimd::exp ~1 ulp, one division, one multiply); measured against the
// double-precision value both measured at most ~3.7 ulps (<= 4.4e-7 relative) -- checked
// here as 6e-7·|y| + 1.1e-36 against the truth and against each other. The absolute floor:
// xsimd::exp flushes results below FLT_MIN (x < -87.3) to 0, so outputs smaller than 87.4·FLT_MIN
// ≈ 1.03e-36 may come out 0.
TEST(Mish, MatchesReferenceAndTruth) {
  check_sizes_and_inplace(mish, mish_ref, 1.1e-36f, 6e-7f, -25.0f, 25.0f);
  std::mt19937 rng(42);
  const auto x = sweep(-100.0f, 40.0f, 20001, rng);
  std::vector<float> y(x.size());
  mish(x.data(), y.data(), x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = mish_exact(x[i]);
    ASSERT_NEAR(y[i], t, 6e-7 * std::fabs(t) + 1.1e-36) << "x=" << x[i];
  }
  const float special[] = {kNaN, kInf, -kInf, 20.0f, 20.000002f, -88.0f, -104.0f};
  float ys[7];
  mish(special, ys, 7);
  EXPECT_TRUE(std::isnan(ys[0]));
  EXPECT_EQ(ys[1], kInf);
  EXPECT_TRUE(std::isnan(ys[2]));  // -inf · tanh(0) = -inf · 0, as PyTorch
  EXPECT_EQ(ys[3], 20.0f);
  EXPECT_EQ(ys[4], 20.000002f);
  EXPECT_NEAR(ys[5], -88.0 * std::exp(-88.0), 1.1e-36);
  EXPECT_EQ(ys[6], 0.0f);
}

// gelu: xsimd::erf is a boost.simd rational approximation (~1-2 ulp); the product adds
// two roundings. Required: within 1e-6 of the reference for every finite input (measured
// 2.4e-7 over a dense sweep of [-25, 25]), and within 4e-7·max(1, |y|) of the exact value
// (measured 4.5e-7 absolute, i.e. ~1-2 ulp, at |y| > 1).
TEST(Gelu, MatchesReferenceAndTruthWithin1e6) {
  check_sizes_and_inplace(gelu, gelu_ref, 1e-6f, 0.0f, -8.0f, 8.0f);
  std::mt19937 rng(43);
  const auto x = sweep(-12.0f, 12.0f, 48001, rng);
  std::vector<float> y(x.size()), y_ref(x.size());
  gelu(x.data(), y.data(), x.size());
  gelu_ref(x.data(), y_ref.data(), x.size());
  double worst_ref = 0.0, worst_exact = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = gelu_exact(x[i]);
    worst_ref = std::max(worst_ref, std::fabs(double(y[i]) - y_ref[i]));
    worst_exact = std::max(worst_exact, std::fabs(y[i] - t) / std::max(1.0, std::fabs(t)));
  }
  EXPECT_LE(worst_ref, 1e-6);
  EXPECT_LE(worst_exact, 4e-7);
  const float special[] = {kNaN, kInf, -kInf, -20.0f, 1e-30f};
  float ys[5];
  gelu(special, ys, 5);
  EXPECT_TRUE(std::isnan(ys[0]));
  EXPECT_EQ(ys[1], kInf);
  EXPECT_TRUE(std::isnan(ys[2]));  // -inf · (1 + erf(-inf)) = -inf · 0, as the formula
  EXPECT_EQ(ys[3], 0.0f);
  EXPECT_FLOAT_EQ(ys[4], 0.5e-30f);
}

// softmax: each output is exp(x - max) (xsimd::exp, ~1 ulp) times 1/sum (two roundings)
// against exp / sum in the reference; the row sums round differently too. Measured 7.4e-7
// relative at 257 columns; checked as 2e-6 relative + 1e-9 absolute.
TEST(Softmax, MatchesReferenceOnAwkwardSizes) {
  std::mt19937 rng(44);
  for (std::size_t rows : {1u, 3u, 7u}) {
    for (std::size_t cols : {1u, 7u, 16u, 17u, 33u, 100u, 257u}) {
      const auto x = random_vector(rows * cols, rng, -10.0f, 10.0f);
      std::vector<float> y(x.size()), y_ref(x.size()), inplace = x;
      softmax_rows(rows, cols, x.data(), y.data());
      softmax_rows_ref(rows, cols, x.data(), y_ref.data());
      softmax_rows_inplace(rows, cols, inplace.data());
      for (std::size_t r = 0; r < rows; ++r) {
        double sum = 0.0;
        for (std::size_t c = 0; c < cols; ++c) {
          const std::size_t i = r * cols + c;
          ASSERT_NEAR(y[i], y_ref[i], 2e-6f * y_ref[i] + 1e-9f) << rows << "x" << cols;
          ASSERT_EQ(inplace[i], y[i]);
          sum += y[i];
        }
        ASSERT_NEAR(sum, 1.0, 1e-5);
      }
    }
  }
}

TEST(Softmax, SpecialValues) {
  float y[8];
  // -inf entries get probability 0; a row's scale does not matter (max subtraction).
  const float a[] = {-kInf, 0.0f, 1e30f, 1e30f};
  softmax_rows(1, 4, a, y);
  EXPECT_EQ(y[0], 0.0f);
  EXPECT_EQ(y[1], 0.0f);
  EXPECT_EQ(y[2], 0.5f);
  EXPECT_EQ(y[3], 0.5f);
  // All -inf, a +inf, or a NaN: the row becomes NaN (0/0 or inf-inf), as in PyTorch.
  const float b[] = {-kInf, -kInf, 1.0f, kInf, 2.0f, kNaN, 3.0f, 4.0f};
  softmax_rows(1, 2, b, y);
  EXPECT_TRUE(std::isnan(y[0]) && std::isnan(y[1]));
  softmax_rows(1, 2, b + 2, y);
  EXPECT_TRUE(std::isnan(y[0]) && std::isnan(y[1]));
  softmax_rows(1, 4, b + 4, y);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(std::isnan(y[i]));
  // Zero sizes: no-op with null pointers.
  softmax_rows(0, 5, nullptr, nullptr);
  softmax_rows(5, 0, nullptr, nullptr);
  mish(nullptr, nullptr, 0);
  gelu_inplace(nullptr, 0);
}

TEST(Activations, AllocateNothing) {
  std::mt19937 rng(45);
  auto x = random_vector(1000, rng, -5.0f, 5.0f);
  std::vector<float> y(1000);
  test::AllocCounter counter;
  for (int i = 0; i < 200; ++i) {
    relu(x.data(), y.data(), 999);
    mish(x.data(), y.data(), 1000);
    gelu(x.data(), y.data(), 997);
    mish_inplace(y.data(), 333);
    softmax_rows(10, 99, x.data(), y.data());
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
