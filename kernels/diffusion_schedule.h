#pragma once
// Diffusion noise schedules (DDPM family), computed into caller arrays.
//
// Everything here is init-time work: T (num_train_timesteps) is small (100 in GenDP), so
// the arrays are filled in plain scalar double and kept in double. The per-step plans in
// kernels/ddpm_step.h and kernels/ddim_step.h read these double arrays and round their
// coefficients to float once, at the end.
//
// Relation to HuggingFace diffusers (DDPMScheduler / DDIMScheduler):
//  - squaredcos_cap_v2: the same formula as diffusers' betas_for_alpha_bar("cosine"), which
//    also evaluates it in float64 (Python math). diffusers then rounds betas to float32 and
//    takes alphas / alphas_cumprod in float32 tensors; we keep double, so our values are
//    the float64 truth and diffusers' differ from them by float32 rounding (relative
//    ~1e-7, never more than a few float ulp).
//  - linear: diffusers uses torch.linspace in float32; we use
//    beta_i = start + (end - start) * i / (T - 1) in double (T = 1 gives beta_start).
//
// Edge cases (all documented results, no UB):
//  - An empty span (T = 0) is a no-op that returns true.
//  - Size mismatches between the output spans return false and write nothing.
//  - Invalid parameters (see each function) return false and write nothing.
#include <cstddef>
#include <cstdint>
#include <span>

namespace gendp::kernels {

enum class BetaSchedule : std::uint8_t {
  kLinear,           // diffusers "linear"
  kSquaredCosCapV2,  // diffusers "squaredcos_cap_v2" (Nichol & Dhariwal 2021 cosine)
};

struct ScheduleConfig {
  BetaSchedule schedule = BetaSchedule::kSquaredCosCapV2;
  double beta_start = 1e-4;  // linear only
  double beta_end = 0.02;    // linear only
  double max_beta = 0.999;   // squaredcos_cap_v2 only (diffusers' default cap)
};

// alpha_bar(t) = cos((t + 0.008) / 1.008 * pi / 2)^2 for t in [0, 1] (t = i / T).
double squaredcos_alpha_bar(double t);

// beta_i = min(1 - alpha_bar((i + 1) / T) / alpha_bar(i / T), max_beta), T = betas.size().
// Returns false (writes nothing) unless 0 < max_beta <= 1 (NaN fails).
bool squaredcos_cap_v2_betas(std::span<double> betas, double max_beta = 0.999);

// beta_i = start + (end - start) * i / (T - 1); T = 1 gives {start}. Returns false (writes
// nothing) unless 0 < start <= 1 and 0 < end <= 1 (NaN fails). start > end is allowed.
bool linear_betas(std::span<double> betas, double beta_start, double beta_end);

// alphas_i = 1 - beta_i; alphas_cumprod_i = prod_{j <= i} alphas_j (left to right, double).
// Returns false (writes nothing) if the sizes differ or any beta is outside (0, 1]
// (NaN fails). beta = 1 gives alpha = 0 and alphas_cumprod 0 from there on.
bool alphas_and_cumprod(std::span<const double> betas, std::span<double> alphas,
                        std::span<double> alphas_cumprod);

// The whole schedule for T = betas.size() steps. Same return contract as above.
bool make_schedule(const ScheduleConfig& config, std::span<double> betas, std::span<double> alphas,
                   std::span<double> alphas_cumprod);

// diffusers' "leading" timestep spacing, used by both DDPMScheduler.set_timesteps and
// DDIMScheduler.set_timesteps: step_ratio = T / N (integer division), timesteps[k] =
// (N - 1 - k) * step_ratio + steps_offset, i.e. arange(0, N) * step_ratio reversed.
// N = timesteps.size(). Returns false (writes nothing) unless 1 <= N <= T,
// steps_offset >= 0 and the largest timestep (N - 1) * step_ratio + steps_offset < T
// (diffusers would index past its arrays there). N = 0 returns false.
bool leading_timesteps(int num_train_timesteps, int steps_offset,
                       std::span<std::int32_t> timesteps);

// The timestep diffusers steps to from t: t - T / N (integer division; negative means "the
// final step", whose alpha_cumprod is 1 with set_alpha_to_one); t - 1 for N = T.
// Returns INT32_MIN (no valid previous step) unless 1 <= N <= T and 0 <= t < T.
std::int32_t previous_timestep(std::int32_t t, int num_train_timesteps, int num_inference_steps);

}  // namespace gendp::kernels
