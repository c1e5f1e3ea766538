#include "kernels/ddpm_step.h"
#include "kernels/scheduler_step_common.h"

#include <cmath>
#include <cstddef>

#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

bool sizes_ok(const DdpmStepPlan& p, std::span<const float> eps, std::span<const float> x_t,
              std::span<const float> z, std::span<float> out) {
  return eps.size() == out.size() && x_t.size() == out.size() &&
         (!p.add_noise || z.size() == out.size());
}

// One element, in the documented order. Shared by the reference and the SIMD tail.
inline float step_one(const DdpmStepPlan& p, float e, float x, const float* z) {
  const float a = p.sqrt_one_minus_alpha_bar * e;
  float x0 = (x - a) * p.inv_sqrt_alpha_bar;
  if (p.clip_sample) x0 = clip_sample_ref(x0, p.clip_range);
  float r = p.x0_coeff * x0 + p.sample_coeff * x;
  if (p.add_noise) r = r + p.noise_std * *z;
  return r;
}

}  // namespace

bool make_ddpm_step_plan(std::span<const double> alphas_cumprod, std::int32_t t,
                         std::int32_t prev_t, const DdpmOptions& options, DdpmStepPlan& plan) {
  double ab_t = 0.0, ab_p = 0.0;
  if (!step_alpha_bars(alphas_cumprod, t, prev_t, options.clip_sample_range, ab_t, ab_p)) {
    return false;
  }

  const double beta_prod_t = 1.0 - ab_t;
  const double beta_prod_p = 1.0 - ab_p;
  const double alpha = ab_t / ab_p;
  const double beta = 1.0 - alpha;
  double var = beta_prod_p / beta_prod_t * beta;
  if (!(var >= 1e-20)) var = 1e-20;  // torch.clamp(variance, min=1e-20)

  DdpmStepPlan p;
  p.t = t;
  p.prev_t = prev_t;
  p.inv_sqrt_alpha_bar = static_cast<float>(1.0 / std::sqrt(ab_t));
  p.sqrt_one_minus_alpha_bar = static_cast<float>(std::sqrt(beta_prod_t));
  p.x0_coeff = static_cast<float>(std::sqrt(ab_p) * beta / beta_prod_t);
  p.sample_coeff = static_cast<float>(std::sqrt(alpha) * beta_prod_p / beta_prod_t);
  p.add_noise = t > 0;
  p.noise_std = p.add_noise ? static_cast<float>(std::sqrt(var)) : 0.0f;
  p.clip_sample = options.clip_sample;
  p.clip_range = options.clip_sample_range;
  plan = p;
  return true;
}

bool ddpm_step_ref(const DdpmStepPlan& plan, std::span<const float> eps, std::span<const float> x_t,
                   std::span<const float> z, std::span<float> out) {
  if (!sizes_ok(plan, eps, x_t, z, out)) return false;
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = step_one(plan, eps[i], x_t[i], plan.add_noise ? &z[i] : nullptr);
  }
  return true;
}

bool ddpm_step(const DdpmStepPlan& plan, std::span<const float> eps, std::span<const float> x_t,
               std::span<const float> z, std::span<float> out) {
  if (!sizes_ok(plan, eps, x_t, z, out)) return false;
  const std::size_t n = out.size();
  const std::size_t n_vec = n - n % kFloatLanes;
  const FloatBatch s1(plan.sqrt_one_minus_alpha_bar), is(plan.inv_sqrt_alpha_bar);
  const FloatBatch c0(plan.x0_coeff), c1(plan.sample_coeff), cs(plan.noise_std);
  const FloatBatch r(plan.clip_range), neg_r(-plan.clip_range);
  std::size_t i = 0;
  for (; i < n_vec; i += kFloatLanes) {
    const FloatBatch e = FloatBatch::load_unaligned(eps.data() + i);
    const FloatBatch x = FloatBatch::load_unaligned(x_t.data() + i);
    const FloatBatch a = s1 * e;
    FloatBatch x0 = (x - a) * is;
    if (plan.clip_sample) x0 = clip_sample_simd(x0, r, neg_r);
    FloatBatch res = c0 * x0 + c1 * x;
    if (plan.add_noise) res = res + cs * FloatBatch::load_unaligned(z.data() + i);
    res.store_unaligned(out.data() + i);
  }
  for (; i < n; ++i) {
    out[i] = step_one(plan, eps[i], x_t[i], plan.add_noise ? &z[i] : nullptr);
  }
  return true;
}

}  // namespace gendp::kernels
