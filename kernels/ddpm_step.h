#pragma once
// One DDPM denoising step x_t -> x_prev on n floats, with diffusers' DDPMScheduler.step
// semantics for prediction_type "epsilon", clip_sample (to [-r, r], r = 1 by default) and
// variance_type "fixed_small":
//
//   ab_t = alphas_cumprod[t],  ab_p = alphas_cumprod[prev_t] (1 if prev_t < 0)
//   alpha = ab_t / ab_p,       beta = 1 - alpha
//   x0    = clip((x_t - sqrt(1 - ab_t) * eps) / sqrt(ab_t))
//   mean  = sqrt(ab_p) * beta / (1 - ab_t) * x0 + sqrt(alpha) * (1 - ab_p) / (1 - ab_t) * x_t
//   var   = max((1 - ab_p) / (1 - ab_t) * beta, 1e-20)
//   x_prev = mean + sqrt(var) * z   if t > 0,   x_prev = mean   if t == 0 (z is not read)
//
// prev_t = t - 1 for the full T-step chain; with num_inference_steps N < T it is
// previous_timestep(t, T, N) = t - T / N (see kernels/diffusion_schedule.h), exactly as
// diffusers (alpha and beta are then the multi-step ratios above, not alphas[t]).
//
// Plan vs kernel: make_ddpm_step_plan computes the per-t coefficients once (in double from
// the double alphas_cumprod, each rounded to float once); the kernels do the vector
// arithmetic in float:
//   a = c.sqrt_one_minus_alpha_bar * eps;  x0 = (x_t - a) * c.inv_sqrt_alpha_bar;  x0 = clip(x0)
//   out = c.x0_coeff * x0 + c.sample_coeff * x_t  [+ c.noise_std * z]
// in that order, in both paths, so ddpm_step (SIMD) and ddpm_step_ref (scalar) are
// bit-identical when the build does not contract a*b+c into FMA (-ffp-contract=off, set in
// CMakeLists.txt). Only *, +, - and compares are used in the vector loop: xsimd 8's NEON float
// division and sqrt are Newton-Raphson approximations, so dividing by sqrt(ab_t) as diffusers does
// would break bit-identity on aarch64; multiplying by the reciprocal (rounded once from double)
// differs from diffusers' division by at most about an ulp of x0.
//
// Edge cases:
//  - n = 0 (all spans empty) is a no-op that returns true.
//  - eps, x_t and out must have the same size, and z too when plan.add_noise; otherwise the
//    kernels return false and write nothing. z is ignored (may be empty) when !add_noise.
//  - out may be the very same array as x_t, eps or z (in-place update): each element reads
//    only its own index. Partially overlapping spans give path-dependent values (no UB).
//  - clip: v > r -> r, v < -r -> -r, else v. NaN stays NaN (like torch.clamp), -0 stays -0.
//  - Non-finite inputs follow IEEE rules. With clipping, an infinite x0 is clipped to +-r, so
//    an infinite eps alone gives a finite result; an infinite x_t reaches the output through
//    sample_coeff (inf, or NaN at t = 0 where sample_coeff = 0), an infinite z through
//    noise_std; a NaN in any input that is read gives NaN.
//  - make_ddpm_step_plan returns false (plan untouched) unless 0 <= t < alphas_cumprod.size(),
//    prev_t < t, 0 < ab_t < 1, 0 < ab_p <= 1, ab_t <= ab_p, and clip range > 0 (NaN fails).
#include <cstdint>
#include <span>

namespace gendp::kernels {

struct DdpmOptions {
  bool clip_sample = true;
  float clip_sample_range = 1.0f;
};

// The coefficients of one step t -> prev_t (the "plan"): 7 floats and 2 flags.
struct DdpmStepPlan {
  std::int32_t t = 0;
  std::int32_t prev_t = -1;
  float inv_sqrt_alpha_bar = 1.0f;        // 1 / sqrt(ab_t)
  float sqrt_one_minus_alpha_bar = 0.0f;  // sqrt(1 - ab_t)
  float x0_coeff = 0.0f;                  // sqrt(ab_p) * beta / (1 - ab_t)
  float sample_coeff = 0.0f;              // sqrt(alpha) * (1 - ab_p) / (1 - ab_t)
  float noise_std = 0.0f;                 // sqrt(var) when add_noise, else 0
  float clip_range = 1.0f;
  bool clip_sample = true;
  bool add_noise = false;  // t > 0
};

// alphas_cumprod: the schedule of kernels/diffusion_schedule.h (T entries).
[[nodiscard]] bool make_ddpm_step_plan(std::span<const double> alphas_cumprod, std::int32_t t,
                                       std::int32_t prev_t, const DdpmOptions& options,
                                       DdpmStepPlan& plan);

// Scalar reference.
[[nodiscard]] bool ddpm_step_ref(const DdpmStepPlan& plan, std::span<const float> eps,
                                 std::span<const float> x_t, std::span<const float> z,
                                 std::span<float> out);
// SIMD (FloatBatch), same results bit for bit.
[[nodiscard]] bool ddpm_step(const DdpmStepPlan& plan, std::span<const float> eps,
                             std::span<const float> x_t, std::span<const float> z,
                             std::span<float> out);

}  // namespace gendp::kernels
