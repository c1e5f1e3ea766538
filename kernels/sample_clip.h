#pragma once
// clip_sample of the DDPM/DDIM schedulers: the predicted x0 clamped to [-r, r]. Scalar and
// SIMD forms with the same comparisons, so both step paths stay bit-identical (NaN passes
// through unchanged in both).
#include "kernels/simd.h"

namespace gendp::kernels {

inline float clip_sample_ref(float v, float r) {
  return v > r ? r : (v < -r ? -r : v);
}

inline FloatBatch clip_sample_simd(FloatBatch v, FloatBatch r, FloatBatch neg_r) {
  return xsimd::select(v > r, r, xsimd::select(v < neg_r, neg_r, v));
}

}  // namespace gendp::kernels
