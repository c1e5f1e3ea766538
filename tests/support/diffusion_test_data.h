#pragma once
// The 100-step squaredcos_cap_v2 schedule written out independently of the kernels, for the
// DDPM and DDIM step tests.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "kernels/diffusion_schedule.h"

namespace gendp::test {

inline constexpr int kScheduleSteps = 100;

// Closed-form cosine alpha_bar products, in double, independent of the kernel.
inline std::vector<double> closed_form_alphas_cumprod() {
  auto ab = [](double t) {
    const double c = std::cos((t + 0.008) / 1.008 * std::numbers::pi / 2.0);
    return c * c;
  };
  std::vector<double> out(kScheduleSteps);
  double prod = 1.0;
  for (int i = 0; i < kScheduleSteps; ++i) {
    double beta =
        1.0 - ab((i + 1.0) / kScheduleSteps) / ab(i / static_cast<double>(kScheduleSteps));
    if (beta > 0.999) beta = 0.999;
    prod *= 1.0 - beta;
    out[i] = prod;
  }
  return out;
}

// The schedule as the kernel computes it.
inline std::vector<double> kernel_alphas_cumprod() {
  std::vector<double> b(kScheduleSteps), a(kScheduleSteps), c(kScheduleSteps);
  EXPECT_TRUE(kernels::make_schedule({}, b, a, c));
  return c;
}

}  // namespace gendp::test
