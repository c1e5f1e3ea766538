#include "sim_bullet/action_noise.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/init_error.h"
#include "kernels/philox.h"

namespace gendp::sim {

void ActionNoiseConfig::validate() const {
  if (!(position_sigma_m >= 0.0 && position_sigma_m <= 0.05)) {
    throw InitError("action noise: position_sigma_m must be in [0, 0.05] m, got " +
                    std::to_string(position_sigma_m));
  }
  if (!(correlation >= 0.0 && correlation < 1.0)) {
    throw InitError("action noise: correlation must be in [0, 1), got " +
                    std::to_string(correlation));
  }
}

ActionNoise::ActionNoise(const ActionNoiseConfig& config, std::uint64_t seed)
    : config_(config), seed_(seed) {
  config_.validate();
}

Action10 ActionNoise::perturb(const Action10& clean, double scale) {
  scale = std::clamp(scale, 0.0, 1.0);
  std::array<float, 3> n{};
  kernels::philox_normal_ref(seed_, kActionNoiseStream, 3 * step_, n);
  ++step_;
  const double rho = config_.correlation;
  const double k = std::sqrt(1.0 - rho * rho) * config_.position_sigma_m;
  for (int i = 0; i < 3; ++i) state_[i] = rho * state_[i] + k * static_cast<double>(n[i]);
  gain_ = std::clamp(scale, gain_ - kGainStep, gain_ + kGainStep);
  applied_ = gain_ * state_;
  Action10 out = clean;
  for (int i = 0; i < 3; ++i) out[i] += applied_[i];
  return out;
}

}  // namespace gendp::sim
