#include "kernels/diffusion_schedule.h"

#include <cmath>
#include <limits>
#include <numbers>

namespace gendp::kernels {

double squaredcos_alpha_bar(double t) {
  const double c = std::cos((t + 0.008) / 1.008 * std::numbers::pi / 2.0);
  return c * c;
}

bool squaredcos_cap_v2_betas(std::span<double> betas, double max_beta) {
  if (!(max_beta > 0.0 && max_beta <= 1.0)) return false;
  const double T = static_cast<double>(betas.size());
  for (std::size_t i = 0; i < betas.size(); ++i) {
    const double t1 = static_cast<double>(i) / T;
    const double t2 = static_cast<double>(i + 1) / T;
    // t1 <= (T - 1) / T keeps the cosine's argument below pi / 2, so alpha_bar(t1) > 0.
    const double beta = 1.0 - squaredcos_alpha_bar(t2) / squaredcos_alpha_bar(t1);
    betas[i] = beta < max_beta ? beta : max_beta;
  }
  return true;
}

bool linear_betas(std::span<double> betas, double beta_start, double beta_end) {
  if (!(beta_start > 0.0 && beta_start <= 1.0 && beta_end > 0.0 && beta_end <= 1.0)) return false;
  const std::size_t n = betas.size();
  if (n == 1) {
    betas[0] = beta_start;
    return true;
  }
  const double span = beta_end - beta_start;
  for (std::size_t i = 0; i < n; ++i) {
    betas[i] = beta_start + span * (static_cast<double>(i) / static_cast<double>(n - 1));
  }
  if (n > 1) betas[n - 1] = beta_end;  // exact endpoint, as linspace guarantees
  return true;
}

bool alphas_and_cumprod(std::span<const double> betas, std::span<double> alphas,
                        std::span<double> alphas_cumprod) {
  if (alphas.size() != betas.size() || alphas_cumprod.size() != betas.size()) return false;
  for (double b : betas) {
    if (!(b > 0.0 && b <= 1.0)) return false;
  }
  double prod = 1.0;
  for (std::size_t i = 0; i < betas.size(); ++i) {
    const double a = 1.0 - betas[i];
    prod *= a;
    alphas[i] = a;
    alphas_cumprod[i] = prod;
  }
  return true;
}

bool make_schedule(const ScheduleConfig& config, std::span<double> betas, std::span<double> alphas,
                   std::span<double> alphas_cumprod) {
  if (alphas.size() != betas.size() || alphas_cumprod.size() != betas.size()) return false;
  // The beta functions write only on success, and every beta they produce is in (0, 1], so
  // alphas_and_cumprod cannot fail after them: nothing is written unless all succeeds.
  bool ok = false;
  switch (config.schedule) {
    case BetaSchedule::kLinear:
      ok = linear_betas(betas, config.beta_start, config.beta_end);
      break;
    case BetaSchedule::kSquaredCosCapV2:
      ok = squaredcos_cap_v2_betas(betas, config.max_beta);
      break;
  }
  return ok && alphas_and_cumprod(betas, alphas, alphas_cumprod);
}

bool leading_timesteps(int num_train_timesteps, int steps_offset,
                       std::span<std::int32_t> timesteps) {
  const std::int64_t T = num_train_timesteps;
  const std::int64_t N = static_cast<std::int64_t>(timesteps.size());
  if (N < 1 || N > T || steps_offset < 0) return false;
  const std::int64_t ratio = T / N;
  if ((N - 1) * ratio + steps_offset >= T) return false;
  for (std::int64_t k = 0; k < N; ++k) {
    timesteps[static_cast<std::size_t>(k)] =
        static_cast<std::int32_t>((N - 1 - k) * ratio + steps_offset);
  }
  return true;
}

std::int32_t previous_timestep(std::int32_t t, int num_train_timesteps, int num_inference_steps) {
  if (num_inference_steps < 1 || num_inference_steps > num_train_timesteps) {
    return std::numeric_limits<std::int32_t>::min();
  }
  if (t < 0 || t >= num_train_timesteps) return std::numeric_limits<std::int32_t>::min();
  return t - num_train_timesteps / num_inference_steps;
}

}  // namespace gendp::kernels
