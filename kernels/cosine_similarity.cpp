#include "kernels/cosine_similarity.h"

#include <cmath>

#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

inline float clamp01(float c) {
  return !(c > 0.0f) ? 0.0f : (c > 1.0f ? 1.0f : c);  // NaN -> 0
}

// Sum of a[i] * b[i] in float with 2 SIMD accumulators and a scalar tail.
inline float dot_simd(const float* a, const float* b, int d) {
  using FB = FloatBatch;
  constexpr int L = static_cast<int>(kFloatLanes);
  FB acc0(0.0f), acc1(0.0f);
  int i = 0;
  for (; i + 2 * L <= d; i += 2 * L) {
    acc0 = xsimd::fma(FB::load_unaligned(a + i), FB::load_unaligned(b + i), acc0);
    acc1 = xsimd::fma(FB::load_unaligned(a + i + L), FB::load_unaligned(b + i + L), acc1);
  }
  for (; i + L <= d; i += L) {
    acc0 = xsimd::fma(FB::load_unaligned(a + i), FB::load_unaligned(b + i), acc0);
  }
  float s = xsimd::hadd(acc0 + acc1);
  for (; i < d; ++i) s += a[i] * b[i];
  return s;
}

}  // namespace

void cosine_similarity_clamped_ref(const float* f, std::int64_t n, int dim, const float* refs,
                                   int num_refs, float* out, std::int64_t out_stride) {
  for (int s = 0; s < num_refs; ++s) {
    const float* r = refs + static_cast<std::int64_t>(s) * dim;
    double rr = 0;
    for (int k = 0; k < dim; ++k) rr += static_cast<double>(r[k]) * r[k];
    const double rn = std::max(std::sqrt(rr), static_cast<double>(kCosineEps));
    for (std::int64_t i = 0; i < n; ++i) {
      const float* fi = f + i * dim;
      double ff = 0, fr = 0;
      for (int k = 0; k < dim; ++k) {
        ff += static_cast<double>(fi[k]) * fi[k];
        fr += static_cast<double>(fi[k]) * r[k];
      }
      const double fn = std::max(std::sqrt(ff), static_cast<double>(kCosineEps));
      out[s * out_stride + i] = clamp01(static_cast<float>(fr / (fn * rn)));
    }
  }
}

void cosine_similarity_clamped(const float* f, std::int64_t n, int dim, const float* refs,
                               int num_refs, float* out, std::int64_t out_stride) {
  constexpr int kMaxRefsAtOnce = 16;
  float rnorm[kMaxRefsAtOnce];
  for (int s0 = 0; s0 < num_refs; s0 += kMaxRefsAtOnce) {
    const int ns = std::min(kMaxRefsAtOnce, num_refs - s0);
    for (int s = 0; s < ns; ++s) {
      const float* r = refs + static_cast<std::int64_t>(s0 + s) * dim;
      rnorm[s] = std::max(std::sqrt(dot_simd(r, r, dim)), kCosineEps);
    }
    for (std::int64_t i = 0; i < n; ++i) {
      const float* fi = f + i * dim;
      const float fn = std::max(std::sqrt(dot_simd(fi, fi, dim)), kCosineEps);
      for (int s = 0; s < ns; ++s) {
        const float* r = refs + static_cast<std::int64_t>(s0 + s) * dim;
        out[(s0 + s) * out_stride + i] = clamp01(dot_simd(fi, r, dim) / (fn * rnorm[s]));
      }
    }
  }
}

}  // namespace gendp::kernels
