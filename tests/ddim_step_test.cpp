#include "kernels/ddim_step.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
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

std::vector<float> wave(std::size_t n, float scale, float phase) {
  std::vector<float> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = scale * std::sin(0.37f * i + phase);
  return v;
}

bool same_bits(float a, float b) {
  return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}

TEST(DdimStep, StepMatchesHandWrittenDiffusersFormula) {
  const auto ab = test_alphas_cumprod();
  const auto kab = kernel_alphas_cumprod();
  const std::vector<float> eps = {0.3f, -1.2f, 2.0f, -2.5f, 0.0f, 0.7f};
  const std::vector<float> x = {0.5f, -0.8f, -1.5f, 1.9f, 0.25f, -0.3f};
  std::vector<float> out(6), out_simd(6);
  // N = 10: 90 -> 80 ... 0 -> final; N = 16: 90 -> 84; full chain 99 -> 98.
  for (auto [t, prev] : std::vector<std::pair<int, int>>{
           {90, 80}, {10, 0}, {0, -10}, {90, 84}, {6, 0}, {99, 98}, {0, -1}}) {
    DdimStepPlan p;
    ASSERT_TRUE(make_ddim_step_plan(kab, t, prev, {}, p));
    const double ab_t = ab[t], ab_p = prev >= 0 ? ab[prev] : 1.0;
    EXPECT_NEAR(p.x0_coeff / std::sqrt(ab_p), 1.0, 1e-6);
    EXPECT_NEAR(p.eps_coeff, std::sqrt(1.0 - ab_p), 1e-7);
    ASSERT_TRUE(ddim_step_ref(p, eps, x, out));
    ASSERT_TRUE(ddim_step(p, eps, x, out_simd));
    for (int i = 0; i < 6; ++i) {
      // diffusers DDIMScheduler.step, eta = 0, written out by hand.
      const double x0u = (x[i] - std::sqrt(1.0 - ab_t) * eps[i]) / std::sqrt(ab_t);
      const double x0 = std::fmin(1.0, std::fmax(-1.0, x0u));
      const double want = std::sqrt(ab_p) * x0 + std::sqrt(1.0 - ab_p) * eps[i];
      const double scale = 1.0 + std::fabs(eps[i]) + std::fabs(x0u) * std::sqrt(ab_p);
      EXPECT_NEAR(out[i], want, 4e-7 * scale) << "t=" << t << " i=" << i;
      EXPECT_TRUE(same_bits(out[i], out_simd[i])) << "t=" << t << " i=" << i;
    }
  }
  DdimStepPlan last;
  ASSERT_TRUE(make_ddim_step_plan(kab, 0, -10, {}, last));
  EXPECT_EQ(last.x0_coeff, 1.0f);  // set_alpha_to_one: the last step returns x0
  EXPECT_EQ(last.eps_coeff, 0.0f);
}

// With eta = 0 and the model returning the true noise of a known x0, every step predicts
// the same x0 and the chain ends on it, for any number of steps.
struct ChainResult {
  double max_err = 0.0;
  double tolerance = 0.0;
};

ChainResult run_ddim_chain(int num_steps, float eps_scale_error) {
  const auto ab = test_alphas_cumprod();     // x_T is made from the closed form ...
  const auto kab = kernel_alphas_cumprod();  // ... the steps use the kernel's schedule
  const std::size_t n = 160;
  std::vector<float> x0(n), eps(n);
  for (std::size_t i = 0; i < n; ++i) {
    x0[i] = 0.9f * std::sin(0.91f * i + 0.3f);  // inside the clip range
    eps[i] = 1.8f * std::cos(1.37f * i + 0.1f);
  }
  std::vector<std::int32_t> ts(num_steps);
  EXPECT_TRUE(leading_timesteps(kT, 0, ts));
  const int t0 = ts[0];
  std::vector<float> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = static_cast<float>(std::sqrt(ab[t0]) * x0[i] + std::sqrt(1.0 - ab[t0]) * eps[i]);
  }
  std::vector<float> model(n);
  for (std::size_t i = 0; i < n; ++i) model[i] = eps[i] * (1.0f + eps_scale_error);
  ChainResult r;
  double inv_sqrt_sum = 0.0;
  for (int k = 0; k < num_steps; ++k) {
    const int t = ts[k];
    DdimStepPlan p;
    EXPECT_TRUE(make_ddim_step_plan(kab, t, previous_timestep(t, kT, num_steps), {}, p));
    EXPECT_TRUE(ddim_step(p, model, x, x));
    inv_sqrt_sum += 1.0 / std::sqrt(ab[t]);
  }
  for (std::size_t i = 0; i < n; ++i) r.max_err = std::fmax(r.max_err, std::fabs(x[i] - x0[i]));
  // Each step's x0 = (x - a) / sqrt(ab_t) turns the float roundings of x and of x - a
  // (|x| <= ~2.7: <= 2 * 2^-24 * 2.7 together) into an x0 error / sqrt(ab_t); later steps
  // scale it back by sqrt(ab_prev), so the per-step errors simply add up.
  r.tolerance = 2.0 * 2.7 * std::ldexp(1.0, -24) * inv_sqrt_sum;
  return r;
}

TEST(DdimStep, TrueNoiseRecoversX0ForAnyStepCount) {
  for (int steps : {1, 10, 16, 100}) {
    const ChainResult r = run_ddim_chain(steps, 0.0f);
    EXPECT_LE(r.max_err, r.tolerance) << steps << " steps";
    char note[96];
    std::snprintf(note, sizeof note, "max_err %.3g tolerance %.3g", r.max_err, r.tolerance);
    RecordProperty("steps_" + std::to_string(steps), note);
    // A model output off by 1% must visibly miss x0: the property can fail.
    const ChainResult bad = run_ddim_chain(steps, 0.01f);
    EXPECT_GT(bad.max_err, 10.0 * r.tolerance) << steps << " steps";
  }
}

TEST(DdimStep, SimdMatchesReferenceBitForBit) {
  const auto kab = kernel_alphas_cumprod();
  for (std::size_t n : {0u, 1u, 7u, 16u, 33u, 160u}) {
    auto eps = wave(n, 2.0f, 0.1f), x = wave(n, 1.5f, 1.3f);
    if (n > 5) {
      eps[3] = std::numeric_limits<float>::quiet_NaN();
      x[4] = std::numeric_limits<float>::infinity();
    }
    for (auto [t, prev] : std::vector<std::pair<int, int>>{{99, 98}, {90, 84}, {37, 36}, {0, -1}}) {
      DdimStepPlan p;
      ASSERT_TRUE(make_ddim_step_plan(kab, t, prev, {}, p));
      std::vector<float> a(n, -9.0f), b(n, 9.0f);
      ASSERT_TRUE(ddim_step_ref(p, eps, x, a));
      ASSERT_TRUE(ddim_step(p, eps, x, b));
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_TRUE(same_bits(a[i], b[i])) << "n=" << n << " t=" << t << " i=" << i;
      }
      if (n > 5) {
        EXPECT_TRUE(std::isnan(a[3]));
        EXPECT_TRUE(std::isfinite(a[4]));  // x0 = +inf is clipped to 1
      }
    }
  }
}

TEST(DdimStep, InPlaceSizeChecksAndBadPlans) {
  const auto kab = kernel_alphas_cumprod();
  DdimStepPlan p;
  ASSERT_TRUE(make_ddim_step_plan(kab, 50, 40, {}, p));
  const auto eps = wave(33, 1.0f, 0.2f);
  auto x = wave(33, 0.8f, 0.4f);
  std::vector<float> out(33);
  ASSERT_TRUE(ddim_step(p, eps, x, out));
  ASSERT_TRUE(ddim_step(p, eps, x, x));
  for (int i = 0; i < 33; ++i) EXPECT_TRUE(same_bits(x[i], out[i])) << i;
  std::vector<float> short_out(32, 5.0f);
  EXPECT_FALSE(ddim_step(p, eps, x, short_out));
  EXPECT_FALSE(ddim_step_ref(p, eps, x, short_out));
  for (float v : short_out) EXPECT_EQ(v, 5.0f);
  EXPECT_TRUE(ddim_step(p, std::span<const float>(), std::span<const float>(), {}));

  DdimStepPlan q;
  q.t = 77;
  EXPECT_FALSE(make_ddim_step_plan(kab, 100, 90, {}, q));
  EXPECT_FALSE(make_ddim_step_plan(kab, 10, 10, {}, q));
  DdimOptions bad;
  bad.clip_sample_range = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(make_ddim_step_plan(kab, 10, 0, bad, q));
  EXPECT_EQ(q.t, 77);
}

TEST(DdimStep, SixteenStepLoopAllocatesNothing) {
  const auto kab = kernel_alphas_cumprod();
  std::vector<std::int32_t> ts(16);
  ASSERT_TRUE(leading_timesteps(kT, 0, ts));
  std::vector<DdimStepPlan> plans(16);
  for (int k = 0; k < 16; ++k) {
    ASSERT_TRUE(make_ddim_step_plan(kab, ts[k], previous_timestep(ts[k], kT, 16), {}, plans[k]));
  }
  auto x = wave(320, 1.0f, 0.0f);
  const auto eps = wave(320, 0.5f, 1.0f);
  test::AllocCounter counter;
  bool ok = true;
  for (int rep = 0; rep < 50; ++rep) {
    for (const auto& p : plans) ok &= ddim_step(p, eps, x, x);
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_TRUE(ok);
}

}  // namespace
}  // namespace gendp::kernels
