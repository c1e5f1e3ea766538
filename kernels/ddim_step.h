#pragma once
// One DDIM denoising step x_t -> x_prev on n floats, with diffusers' DDIMScheduler.step
// semantics for eta = 0 (deterministic), prediction_type "epsilon", clip_sample (to [-r, r],
// r = 1 by default), set_alpha_to_one = True and use_clipped_model_output = False:
//
//   ab_t = alphas_cumprod[t],  ab_p = alphas_cumprod[prev_t] (1 if prev_t < 0)
//   x0     = clip((x_t - sqrt(1 - ab_t) * eps) / sqrt(ab_t))
//   x_prev = sqrt(ab_p) * x0 + sqrt(1 - ab_p) * eps
//
// With N inference steps the timesteps are leading_timesteps(T, 0, N) (diffusers' "leading"
// spacing, steps_offset 0) and prev_t = previous_timestep(t, T, N) = t - T / N; see
// kernels/diffusion_schedule.h. The last step (prev_t < 0) returns x0 itself (ab_p = 1).
//
// Plan vs kernel: make_ddim_step_plan computes the per-t coefficients once (in double from
// the double alphas_cumprod, each rounded to float once); the kernels do, in float and in
// this order in both paths:
//   a = c.sqrt_one_minus_alpha_bar * eps;  x0 = (x_t - a) * c.inv_sqrt_alpha_bar;  x0 = clip(x0)
//   out = c.x0_coeff * x0 + c.eps_coeff * eps
// so ddim_step (SIMD) and ddim_step_ref (scalar) are bit-identical when the build does not
// contract a*b+c into FMA (-ffp-contract=off, set in CMakeLists.txt). Only *, +, - and
// compares are used in the vector loop: xsimd 8's NEON float division and sqrt are
// Newton-Raphson approximations, so dividing by sqrt(ab_t) as diffusers does would break
// bit-identity on aarch64; multiplying by the reciprocal (rounded once from double) differs
// from diffusers' division by at most about an ulp of x0.
//
// Edge cases:
//  - n = 0 (all spans empty) is a no-op that returns true.
//  - eps, x_t and out must have the same size; otherwise the kernels return false and write
//    nothing.
//  - out may be the very same array as x_t or eps (in-place update): each element reads
//    only its own index. Partially overlapping spans give path-dependent values (no UB).
//  - clip: v > r -> r, v < -r -> -r, else v. NaN stays NaN (like torch.clamp), -0 stays -0.
//  - Non-finite inputs follow IEEE rules. With clipping, an infinite x0 is clipped to +-r, so
//    an infinite x_t alone gives a finite result; an infinite eps reaches the output through
//    eps_coeff (inf, or NaN at the last step where eps_coeff = 0); a NaN in any input gives NaN.
//  - eta > 0 (stochastic DDIM) is not implemented.
//  - make_ddim_step_plan returns false (plan untouched) unless 0 <= t < alphas_cumprod.size(),
//    prev_t < t, 0 < ab_t < 1, 0 < ab_p <= 1, ab_t <= ab_p, and clip range > 0 (NaN fails).
#include <cstdint>
#include <span>

namespace gendp::kernels {

struct DdimOptions {
  bool clip_sample = true;
  float clip_sample_range = 1.0f;
};

// The coefficients of one step t -> prev_t (the "plan").
struct DdimStepPlan {
  std::int32_t t = 0;
  std::int32_t prev_t = -1;
  float inv_sqrt_alpha_bar = 1.0f;        // 1 / sqrt(ab_t)
  float sqrt_one_minus_alpha_bar = 0.0f;  // sqrt(1 - ab_t)
  float x0_coeff = 1.0f;                  // sqrt(ab_p)
  float eps_coeff = 0.0f;                 // sqrt(1 - ab_p)
  float clip_range = 1.0f;
  bool clip_sample = true;
};

[[nodiscard]] bool make_ddim_step_plan(std::span<const double> alphas_cumprod, std::int32_t t,
                                       std::int32_t prev_t, const DdimOptions& options,
                                       DdimStepPlan& plan);

// Scalar reference.
[[nodiscard]] bool ddim_step_ref(const DdimStepPlan& plan, std::span<const float> eps,
                                 std::span<const float> x_t, std::span<float> out);
// SIMD (FloatBatch), same results bit for bit.
[[nodiscard]] bool ddim_step(const DdimStepPlan& plan, std::span<const float> eps,
                             std::span<const float> x_t, std::span<float> out);

}  // namespace gendp::kernels
