#include "kernels/ddim_step.h"
#include "kernels/scheduler_step_common.h"

#include <cmath>
#include <cstddef>

#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

// One element, in the documented order. Shared by the reference and the SIMD tail.
inline float step_one(const DdimStepPlan& p, float e, float x) {
  const float a = p.sqrt_one_minus_alpha_bar * e;
  float x0 = (x - a) * p.inv_sqrt_alpha_bar;
  if (p.clip_sample) x0 = clip_sample_ref(x0, p.clip_range);
  return p.x0_coeff * x0 + p.eps_coeff * e;
}

}  // namespace

bool make_ddim_step_plan(std::span<const double> alphas_cumprod, std::int32_t t,
                         std::int32_t prev_t, const DdimOptions& options, DdimStepPlan& plan) {
  double ab_t = 0.0, ab_p = 0.0;
  if (!step_alpha_bars(alphas_cumprod, t, prev_t, options.clip_sample_range, ab_t, ab_p)) {
    return false;
  }

  DdimStepPlan p;
  p.t = t;
  p.prev_t = prev_t;
  p.inv_sqrt_alpha_bar = static_cast<float>(1.0 / std::sqrt(ab_t));
  p.sqrt_one_minus_alpha_bar = static_cast<float>(std::sqrt(1.0 - ab_t));
  p.x0_coeff = static_cast<float>(std::sqrt(ab_p));
  // eta = 0: std_dev_t = 0, so the direction is sqrt(1 - ab_p - 0) * eps.
  p.eps_coeff = static_cast<float>(std::sqrt(1.0 - ab_p));
  p.clip_sample = options.clip_sample;
  p.clip_range = options.clip_sample_range;
  plan = p;
  return true;
}

bool ddim_step_ref(const DdimStepPlan& plan, std::span<const float> eps, std::span<const float> x_t,
                   std::span<float> out) {
  if (eps.size() != out.size() || x_t.size() != out.size()) return false;
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = step_one(plan, eps[i], x_t[i]);
  return true;
}

bool ddim_step(const DdimStepPlan& plan, std::span<const float> eps, std::span<const float> x_t,
               std::span<float> out) {
  if (eps.size() != out.size() || x_t.size() != out.size()) return false;
  const std::size_t n = out.size();
  const std::size_t n_vec = n - n % kFloatLanes;
  const FloatBatch s1(plan.sqrt_one_minus_alpha_bar), is(plan.inv_sqrt_alpha_bar);
  const FloatBatch c0(plan.x0_coeff), ce(plan.eps_coeff);
  const FloatBatch r(plan.clip_range), neg_r(-plan.clip_range);
  std::size_t i = 0;
  for (; i < n_vec; i += kFloatLanes) {
    const FloatBatch e = FloatBatch::load_unaligned(eps.data() + i);
    const FloatBatch x = FloatBatch::load_unaligned(x_t.data() + i);
    const FloatBatch a = s1 * e;
    FloatBatch x0 = (x - a) * is;
    if (plan.clip_sample) x0 = clip_sample_simd(x0, r, neg_r);
    const FloatBatch res = c0 * x0 + ce * e;
    res.store_unaligned(out.data() + i);
  }
  for (; i < n; ++i) out[i] = step_one(plan, eps[i], x_t[i]);
  return true;
}

}  // namespace gendp::kernels
