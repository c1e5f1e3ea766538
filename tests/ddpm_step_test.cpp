#include "kernels/ddpm_step.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "kernels/diffusion_schedule.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/diffusion_test_data.h"

namespace gendp::kernels {
namespace {

constexpr int kT = test::kScheduleSteps;
const auto test_alphas_cumprod = test::closed_form_alphas_cumprod;
using test::kernel_alphas_cumprod;

// diffusers' DDPMScheduler.step for one element, written out by hand in double.
double ddpm_expected(const std::vector<double>& ab, int t, int prev_t, double eps, double x,
                     double z) {
  const double ab_t = ab[t];
  const double ab_p = prev_t >= 0 ? ab[prev_t] : 1.0;
  const double alpha = ab_t / ab_p, beta = 1.0 - alpha;
  double x0 = (x - std::sqrt(1.0 - ab_t) * eps) / std::sqrt(ab_t);
  x0 = std::fmin(1.0, std::fmax(-1.0, x0));
  const double mean = std::sqrt(ab_p) * beta / (1.0 - ab_t) * x0 +
                      std::sqrt(alpha) * (1.0 - ab_p) / (1.0 - ab_t) * x;
  if (t == 0) return mean;
  const double var = std::fmax((1.0 - ab_p) / (1.0 - ab_t) * beta, 1e-20);
  return mean + std::sqrt(var) * z;
}

std::vector<float> wave(std::size_t n, float scale, float phase) {
  std::vector<float> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = scale * std::sin(0.37f * i + phase);
  return v;
}

bool same_bits(float a, float b) {
  return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}

TEST(DdpmStep, PlanCoefficientsMatchClosedForm) {
  const auto ab = test_alphas_cumprod();
  const auto kab = kernel_alphas_cumprod();
  for (int t : {99, 98, 50, 10, 1, 0}) {
    DdpmStepPlan p;
    ASSERT_TRUE(make_ddpm_step_plan(kab, t, t - 1, {}, p)) << t;
    const double ab_t = ab[t], ab_p = t > 0 ? ab[t - 1] : 1.0;
    const double beta_t = 1.0 - ab_t / ab_p;  // = betas[t] up to rounding
    EXPECT_NEAR(p.inv_sqrt_alpha_bar * std::sqrt(ab_t), 1.0, 1e-6) << t;
    EXPECT_NEAR(p.sqrt_one_minus_alpha_bar / std::sqrt(1.0 - ab_t), 1.0, 1e-6) << t;
    EXPECT_NEAR(p.x0_coeff / (std::sqrt(ab_p) * beta_t / (1.0 - ab_t)), 1.0, 1e-6) << t;
    if (t > 0) {
      EXPECT_NEAR(p.sample_coeff / (std::sqrt(1.0 - beta_t) * (1.0 - ab_p) / (1.0 - ab_t)), 1.0,
                  1e-6)
          << t;
      EXPECT_NEAR(p.noise_std / std::sqrt(beta_t * (1.0 - ab_p) / (1.0 - ab_t)), 1.0, 1e-6) << t;
      EXPECT_TRUE(p.add_noise);
    } else {
      // t = 0: ab_prev = 1, so x_prev = x0 exactly and no noise is added.
      EXPECT_EQ(p.x0_coeff, 1.0f);
      EXPECT_EQ(p.sample_coeff, 0.0f);
      EXPECT_EQ(p.noise_std, 0.0f);
      EXPECT_FALSE(p.add_noise);
    }
  }
  // t = 99: beta_99 = 0.999 (the cap), so sqrt(alpha_99) = sqrt(0.001).
  DdpmStepPlan p99;
  ASSERT_TRUE(make_ddpm_step_plan(kab, 99, 98, {}, p99));
  EXPECT_NEAR(p99.sample_coeff / (std::sqrt(0.001) * (1.0 - ab[98]) / (1.0 - ab[99])), 1.0, 1e-6);
}

TEST(DdpmStep, StepMatchesHandWrittenDiffusersFormula) {
  const auto ab = test_alphas_cumprod();
  const auto kab = kernel_alphas_cumprod();
  // A few elements, including ones whose x0 prediction is clipped at +1 and -1.
  const std::vector<float> eps = {0.3f, -1.2f, 2.0f, -2.5f, 0.0f, 0.7f, -0.05f};
  const std::vector<float> x = {0.5f, -0.8f, -1.5f, 1.9f, 0.25f, -0.3f, 1.0f};
  const std::vector<float> z = {-0.4f, 1.1f, 0.0f, 0.9f, -1.7f, 0.2f, 2.2f};
  std::vector<float> out_ref(7), out_simd(7);
  // Full-chain steps and N = 10 inference steps (prev = t - 10).
  const std::vector<std::pair<int, int>> steps = {{99, 98}, {50, 49}, {1, 0},  {0, -1},
                                                  {90, 80}, {40, 30}, {0, -10}};
  int clipped = 0;
  for (auto [t, prev] : steps) {
    DdpmStepPlan p;
    ASSERT_TRUE(make_ddpm_step_plan(kab, t, prev, {}, p));
    ASSERT_TRUE(ddpm_step_ref(p, eps, x, z, out_ref));
    ASSERT_TRUE(ddpm_step(p, eps, x, z, out_simd));
    for (int i = 0; i < 7; ++i) {
      const double want = ddpm_expected(ab, t, prev, eps[i], x[i], z[i]);
      const double x0 = (x[i] - std::sqrt(1.0 - ab[t]) * eps[i]) / std::sqrt(ab[t]);
      clipped += std::fabs(x0) > 1.0;
      // float arithmetic: a few ulp of the largest intermediate. The unclipped x0 term
      // (x - sqrt(1 - ab) eps) / sqrt(ab) * x0_coeff carries the rounding of x - a / sqrt(ab).
      const double ab_p = prev >= 0 ? ab[prev] : 1.0;
      const double x0_coeff = std::sqrt(ab_p) * (1.0 - ab[t] / ab_p) / (1.0 - ab[t]);
      const double scale = 1.0 + std::fabs(x[i]) + std::fabs(z[i]) + std::fabs(x0) * x0_coeff;
      EXPECT_NEAR(out_ref[i], want, 4e-7 * scale) << "t=" << t << " i=" << i;
      EXPECT_TRUE(same_bits(out_ref[i], out_simd[i])) << "t=" << t << " i=" << i;
    }
  }
  EXPECT_GT(clipped, 5);  // the clip branch was exercised
}

TEST(DdpmStep, NoClipOption) {
  const auto kab = kernel_alphas_cumprod();
  DdpmOptions opt;
  opt.clip_sample = false;
  DdpmStepPlan p;
  ASSERT_TRUE(make_ddpm_step_plan(kab, 0, -1, opt, p));
  const std::vector<float> eps = {0.0f}, x = {3.0f};
  std::vector<float> out(1);
  ASSERT_TRUE(ddpm_step_ref(p, eps, x, {}, out));
  EXPECT_NEAR(out[0], 3.0 / std::sqrt(kab[0]), 1e-6);  // x0 = x / sqrt(ab_0), not clipped
  ASSERT_TRUE(make_ddpm_step_plan(kab, 0, -1, {}, p));
  ASSERT_TRUE(ddpm_step(p, eps, x, {}, out));
  EXPECT_EQ(out[0], 1.0f);
}

TEST(DdpmStep, SimdMatchesReferenceBitForBit) {
  const auto kab = kernel_alphas_cumprod();
  for (std::size_t n : {0u, 1u, 7u, 16u, 33u, 160u}) {
    auto eps = wave(n, 2.0f, 0.1f), x = wave(n, 1.5f, 1.3f), z = wave(n, 1.0f, 2.9f);
    if (n > 5) {
      eps[3] = std::numeric_limits<float>::quiet_NaN();
      x[5] = -0.0f;
      eps[5] = 0.0f;
    }
    for (int t : {99, 37, 1, 0}) {
      DdpmStepPlan p;
      ASSERT_TRUE(make_ddpm_step_plan(kab, t, t - 1, {}, p));
      std::vector<float> a(n, -9.0f), b(n, 9.0f);
      ASSERT_TRUE(ddpm_step_ref(p, eps, x, z, a));
      ASSERT_TRUE(ddpm_step(p, eps, x, z, b));
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_TRUE(same_bits(a[i], b[i])) << "n=" << n << " t=" << t << " i=" << i;
      }
      if (n > 5) {
        EXPECT_TRUE(std::isnan(a[3]));  // NaN propagates through the clip
      }
    }
  }
}

TEST(DdpmStep, InPlaceAndSizeChecks) {
  const auto kab = kernel_alphas_cumprod();
  DdpmStepPlan p;
  ASSERT_TRUE(make_ddpm_step_plan(kab, 42, 41, {}, p));
  const auto eps = wave(33, 1.0f, 0.2f), z = wave(33, 1.0f, 0.7f);
  auto x = wave(33, 0.8f, 0.4f);
  std::vector<float> out(33);
  ASSERT_TRUE(ddpm_step(p, eps, x, z, out));
  ASSERT_TRUE(ddpm_step(p, eps, x, z, x));  // out aliases x_t
  for (int i = 0; i < 33; ++i) EXPECT_TRUE(same_bits(x[i], out[i])) << i;

  std::vector<float> short_out(32, 5.0f);
  EXPECT_FALSE(ddpm_step(p, eps, x, z, short_out));
  EXPECT_FALSE(ddpm_step_ref(p, eps, x, z, short_out));
  for (float v : short_out) EXPECT_EQ(v, 5.0f);
  EXPECT_FALSE(ddpm_step(p, eps, x, {}, out));  // t > 0 needs the noise
  DdpmStepPlan p0;
  ASSERT_TRUE(make_ddpm_step_plan(kab, 0, -1, {}, p0));
  EXPECT_TRUE(ddpm_step(p0, eps, x, {}, out));  // t = 0 ignores it
}

TEST(DdpmStep, PlanRejectsBadInput) {
  const auto kab = kernel_alphas_cumprod();
  DdpmStepPlan p;
  p.t = 77;
  EXPECT_FALSE(make_ddpm_step_plan(kab, 100, 99, {}, p));
  EXPECT_FALSE(make_ddpm_step_plan(kab, -1, -2, {}, p));
  EXPECT_FALSE(make_ddpm_step_plan(kab, 5, 5, {}, p));
  EXPECT_FALSE(make_ddpm_step_plan(kab, 5, 7, {}, p));
  DdpmOptions bad;
  bad.clip_sample_range = 0.0f;
  EXPECT_FALSE(make_ddpm_step_plan(kab, 5, 4, bad, p));
  std::vector<double> ones(3, 1.0);
  EXPECT_FALSE(make_ddpm_step_plan(ones, 2, 1, {}, p));  // 1 - ab_t = 0
  std::vector<double> rising = {0.5, 0.9};
  EXPECT_FALSE(make_ddpm_step_plan(rising, 1, 0, {}, p));  // ab_t > ab_prev
  EXPECT_EQ(p.t, 77);                                      // untouched
}

TEST(DdpmStep, VarianceIsClampedAt1e20) {
  // ab_p == ab_t gives beta = 0 and variance 0 -> 1e-20 (std 1e-10).
  std::vector<double> flat = {0.5, 0.5};
  DdpmStepPlan p;
  ASSERT_TRUE(make_ddpm_step_plan(flat, 1, 0, {}, p));
  EXPECT_FLOAT_EQ(p.noise_std, 1e-10f);
}

TEST(DdpmStep, FullChainLoopAllocatesNothing) {
  const auto kab = kernel_alphas_cumprod();
  std::vector<DdpmStepPlan> plans(kT);
  for (int t = 0; t < kT; ++t) ASSERT_TRUE(make_ddpm_step_plan(kab, t, t - 1, {}, plans[t]));
  auto x = wave(320, 1.0f, 0.0f);
  const auto eps = wave(320, 0.5f, 1.0f), z = wave(320, 1.0f, 2.0f);
  test::AllocCounter counter;
  bool ok = true;
  for (int rep = 0; rep < 10; ++rep) {
    for (int t = kT - 1; t >= 0; --t) ok &= ddpm_step(plans[t], eps, x, z, x);
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_TRUE(ok);
  for (float v : x) EXPECT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace gendp::kernels
