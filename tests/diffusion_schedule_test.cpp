#include "kernels/diffusion_schedule.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

namespace gendp::kernels {
namespace {

// The cosine alpha_bar written out again here, independently of the kernel.
double alpha_bar(double t) {
  const double c = std::cos((t + 0.008) / 1.008 * std::numbers::pi / 2.0);
  return c * c;
}

TEST(DiffusionSchedule, CosineKnownValuesForT100) {
  std::vector<double> betas(100), alphas(100), cumprod(100);
  ASSERT_TRUE(make_schedule({}, betas, alphas, cumprod));
  // Values from CPython's math module (float64, the arithmetic of diffusers'
  // betas_for_alpha_bar): min(1 - ab((i+1)/100) / ab(i/100), 0.999).
  EXPECT_NEAR(betas[0], 0.0006312815983416931, 1e-17);
  EXPECT_NEAR(betas[1], 0.0011169370373218523, 1e-17);
  EXPECT_NEAR(betas[50], 0.03154633936072582, 1e-16);
  EXPECT_NEAR(betas[98], 0.7499392803846627, 1e-15);
  // The same from the formula in this test.
  EXPECT_DOUBLE_EQ(betas[0], 1.0 - alpha_bar(0.01) / alpha_bar(0.0));
  EXPECT_DOUBLE_EQ(betas[98], 1.0 - alpha_bar(0.99) / alpha_bar(0.98));
  // The last beta is 1 - ab(1)/ab(0.99) = 1 - ~1e-29 = 1 before the cap: clipped to 0.999.
  EXPECT_GE(1.0 - alpha_bar(1.0) / alpha_bar(0.99), 0.999);
  EXPECT_EQ(betas[99], 0.999);
  for (int i = 0; i < 99; ++i) EXPECT_LT(betas[i], 0.999) << i;  // only the last is capped
  // CPython: prod(1 - beta) for the first 1, 50, 99 and 100 betas.
  EXPECT_NEAR(cumprod[0], 0.9993687184016583, 1e-15);
  EXPECT_NEAR(cumprod[49], 0.49384359044063775, 1e-14);
  EXPECT_NEAR(cumprod[98] / 0.00024285722793500596, 1.0, 1e-12);
  EXPECT_NEAR(cumprod[99] / 2.4285722793500615e-07, 1.0, 1e-12);
}

TEST(DiffusionSchedule, CumprodIsTheProductOfAlphas) {
  std::vector<double> betas(100), alphas(100), cumprod(100);
  ASSERT_TRUE(make_schedule({}, betas, alphas, cumprod));
  double prod = 1.0;
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(alphas[i], 1.0 - betas[i]);
    prod *= 1.0 - betas[i];
    EXPECT_EQ(cumprod[i], prod);
    EXPECT_GT(cumprod[i], 0.0);
    EXPECT_LT(cumprod[i], 1.0);
    if (i > 0) {
      EXPECT_LT(cumprod[i], cumprod[i - 1]);
      EXPECT_GT(betas[i], betas[i - 1]);  // the cosine schedule's betas increase
    }
    EXPECT_GT(betas[i], 0.0);
  }
  // Without the cap, alpha_bar telescopes: cumprod[i] = ab((i+1)/T) / ab(0).
  for (int i : {0, 10, 50, 97}) {
    EXPECT_NEAR(cumprod[i] / (alpha_bar((i + 1) / 100.0) / alpha_bar(0.0)), 1.0, 1e-13) << i;
  }
}

TEST(DiffusionSchedule, CapIsConfigurable) {
  std::vector<double> betas(100);
  ASSERT_TRUE(squaredcos_cap_v2_betas(betas, 0.5));
  int capped = 0;
  for (int i = 0; i < 100; ++i) {
    const double raw = 1.0 - alpha_bar((i + 1) / 100.0) / alpha_bar(i / 100.0);
    EXPECT_EQ(betas[i], raw < 0.5 ? raw : 0.5) << i;
    capped += raw >= 0.5;
  }
  EXPECT_EQ(capped, 3);  // betas 97 (0.555), 98 (0.750) and 99 (1.0)
  EXPECT_FALSE(squaredcos_cap_v2_betas(betas, 0.0));
  EXPECT_FALSE(squaredcos_cap_v2_betas(betas, 1.5));
  EXPECT_FALSE(squaredcos_cap_v2_betas(betas, std::numeric_limits<double>::quiet_NaN()));
}

TEST(DiffusionSchedule, LinearEndpointsAndSpacing) {
  std::vector<double> betas(100);
  ASSERT_TRUE(linear_betas(betas, 1e-4, 0.02));
  EXPECT_EQ(betas[0], 1e-4);
  EXPECT_EQ(betas[99], 0.02);
  for (int i = 1; i < 100; ++i) EXPECT_NEAR(betas[i] - betas[i - 1], (0.02 - 1e-4) / 99, 1e-16);
  std::array<double, 1> one{};
  ASSERT_TRUE(linear_betas(one, 0.3, 0.5));
  EXPECT_EQ(one[0], 0.3);
  EXPECT_FALSE(linear_betas(betas, 0.0, 0.02));
  EXPECT_FALSE(linear_betas(betas, 1e-4, 1.5));

  std::vector<double> alphas(100), cumprod(100);
  ScheduleConfig cfg;
  cfg.schedule = BetaSchedule::kLinear;
  ASSERT_TRUE(make_schedule(cfg, betas, alphas, cumprod));
  EXPECT_EQ(cumprod[0], 1.0 - 1e-4);
}

TEST(DiffusionSchedule, EdgeCases) {
  std::vector<double> a(10), b(10), c(9);
  EXPECT_TRUE(make_schedule({}, std::span<double>(), std::span<double>(), std::span<double>()));
  c.assign(9, -7.0);
  EXPECT_FALSE(make_schedule({}, a, b, c));
  for (double v : c) EXPECT_EQ(v, -7.0);  // nothing written
  std::vector<double> bad_betas = {0.1, 0.0, 0.2};
  std::vector<double> al(3, -1.0), cp(3, -1.0);
  EXPECT_FALSE(alphas_and_cumprod(bad_betas, al, cp));
  EXPECT_EQ(al[0], -1.0);
  bad_betas[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(alphas_and_cumprod(bad_betas, al, cp));
  bad_betas[1] = 1.0;  // allowed: alpha 0, cumprod 0 from there on
  ASSERT_TRUE(alphas_and_cumprod(bad_betas, al, cp));
  EXPECT_EQ(cp[1], 0.0);
  EXPECT_EQ(cp[2], 0.0);
}

TEST(DiffusionSchedule, LeadingTimestepsLikeDiffusers) {
  std::vector<std::int32_t> ts(10);
  ASSERT_TRUE(leading_timesteps(100, 0, ts));
  EXPECT_EQ(ts, (std::vector<std::int32_t>{90, 80, 70, 60, 50, 40, 30, 20, 10, 0}));
  ts.resize(16);  // step_ratio = 100 // 16 = 6: arange(16) * 6 reversed
  ASSERT_TRUE(leading_timesteps(100, 0, ts));
  for (int k = 0; k < 16; ++k) EXPECT_EQ(ts[k], (15 - k) * 6) << k;
  ts.resize(100);
  ASSERT_TRUE(leading_timesteps(100, 0, ts));
  for (int k = 0; k < 100; ++k) EXPECT_EQ(ts[k], 99 - k);
  ts.resize(1);
  ASSERT_TRUE(leading_timesteps(100, 0, ts));
  EXPECT_EQ(ts[0], 0);
  ts.resize(3);  // ratio 33: 66, 33, 0; with steps_offset 1: 67, 34, 1
  ASSERT_TRUE(leading_timesteps(100, 1, ts));
  EXPECT_EQ(ts, (std::vector<std::int32_t>{67, 34, 1}));

  ts.assign(101, -5);
  EXPECT_FALSE(leading_timesteps(100, 0, ts));  // N > T
  EXPECT_EQ(ts[0], -5);
  ts.resize(100);
  EXPECT_FALSE(leading_timesteps(100, 1, ts));  // 99 + 1 would index past T
  EXPECT_FALSE(leading_timesteps(100, -1, ts));
  EXPECT_FALSE(leading_timesteps(100, 0, std::span<std::int32_t>()));
}

TEST(DiffusionSchedule, PreviousTimestep) {
  EXPECT_EQ(previous_timestep(99, 100, 100), 98);
  EXPECT_EQ(previous_timestep(0, 100, 100), -1);
  EXPECT_EQ(previous_timestep(90, 100, 10), 80);
  EXPECT_EQ(previous_timestep(0, 100, 10), -10);
  EXPECT_EQ(previous_timestep(84, 100, 16), 78);
  constexpr auto kNone = std::numeric_limits<std::int32_t>::min();
  EXPECT_EQ(previous_timestep(100, 100, 10), kNone);
  EXPECT_EQ(previous_timestep(-1, 100, 10), kNone);
  EXPECT_EQ(previous_timestep(5, 100, 0), kNone);
  EXPECT_EQ(previous_timestep(5, 100, 101), kNone);
}

}  // namespace
}  // namespace gendp::kernels
