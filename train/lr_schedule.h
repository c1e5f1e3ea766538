#pragma once
// Learning-rate multiplier: linear warm-up, then half a cosine down to 0 (the schedule
// Diffusion Policy uses through diffusers' get_cosine_schedule_with_warmup, num_cycles 0.5).
//   step <  warmup: step / max(1, warmup)
//   step >= warmup: max(0, 0.5 (1 + cos(pi * p))),  p = min(1, (step - warmup) / max(1, total -
//   warmup))
// `step` counts optimiser steps already taken (the multiplier for the next one).
#include <cstdint>

namespace gendp::train {

double cosine_warmup_factor(std::int64_t step, std::int64_t warmup_steps, std::int64_t total_steps);

}  // namespace gendp::train
