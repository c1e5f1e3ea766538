#pragma once
// Pieces shared by the DDPM and DDIM step kernels.
#include <cstddef>
#include <cstdint>
#include <span>

#include "kernels/simd.h"

namespace gendp::kernels {

// The alpha-bar pair of one step t -> prev_t (ab_p = 1 past the last step), or false when
// t is out of range, prev_t >= t, the clip range is not > 0 (NaN fails), or the pair is not
// 0 < ab_t < 1, 0 < ab_p <= 1, ab_t <= ab_p.
inline bool step_alpha_bars(std::span<const double> alphas_cumprod, std::int32_t t,
                            std::int32_t prev_t, float clip_range, double& ab_t, double& ab_p) {
  if (t < 0 || static_cast<std::size_t>(t) >= alphas_cumprod.size() || prev_t >= t) return false;
  if (!(clip_range > 0.0f)) return false;
  ab_t = alphas_cumprod[static_cast<std::size_t>(t)];
  ab_p = prev_t >= 0 ? alphas_cumprod[static_cast<std::size_t>(prev_t)] : 1.0;
  return ab_t > 0.0 && ab_t < 1.0 && ab_p > 0.0 && ab_p <= 1.0 && ab_t <= ab_p;
}

// clip_sample: the predicted x0 clamped to [-r, r]. Scalar and SIMD forms with the same
// comparisons, so both step paths stay bit-identical (NaN passes through in both).

inline float clip_sample_ref(float v, float r) {
  return v > r ? r : (v < -r ? -r : v);
}

inline FloatBatch clip_sample_simd(FloatBatch v, FloatBatch r, FloatBatch neg_r) {
  return xsimd::select(v > r, r, xsimd::select(v < neg_r, neg_r, v));
}

}  // namespace gendp::kernels
