#include "train/lr_schedule.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gendp::train {

double cosine_warmup_factor(std::int64_t step, std::int64_t warmup_steps,
                            std::int64_t total_steps) {
  if (step < warmup_steps) {
    return static_cast<double>(step) / static_cast<double>(std::max<std::int64_t>(1, warmup_steps));
  }
  const double progress =
      static_cast<double>(step - warmup_steps) /
      static_cast<double>(std::max<std::int64_t>(1, total_steps - warmup_steps));
  // Past the end the factor stays 0 (diffusers' formula would rise again).
  return std::max(0.0, 0.5 * (1.0 + std::cos(std::numbers::pi * std::min(progress, 1.0))));
}

}  // namespace gendp::train
