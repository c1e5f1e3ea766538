#include "kernels/sinusoidal_embedding.h"

#include <algorithm>
#include <cmath>

// GCC 12 at -O2 with the sanitizers warns -Wmaybe-uninitialized inside xsimd's scalar
// __kernel_rem_pio2 (the large-argument sin/cos reduction, xsimd_rem_pio2.hpp, whose fq[] is
// written before it is read): a false positive in a header function, so the pragma must
// surround the include. (The AVX-512 intrinsics' own false positives are handled in simd.h.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "kernels/simd.h"
#pragma GCC diagnostic pop

namespace gendp::kernels {
namespace {

constexpr std::size_t kLanes = kFloatLanes;

// -ln(10000) / (half - 1) rounded to float; 0 when half == 1 (every exponent is then 0).
float negative_scale(std::size_t half) {
  if (half <= 1) return 0.0f;
  return static_cast<float>(-std::log(10000.0) / static_cast<double>(half - 1));
}

}  // namespace

void sinusoidal_embedding_ref(const float* t, std::size_t count, std::size_t dim, float* out) {
  const std::size_t half = dim / 2;
  if (half == 0) return;
  const float neg_scale = negative_scale(half);
  for (std::size_t b = 0; b < count; ++b) {
    float* row = out + b * 2 * half;
    for (std::size_t i = 0; i < half; ++i) {
      const float freq = std::exp(static_cast<float>(i) * neg_scale);
      const float arg = t[b] * freq;
      row[i] = std::sin(arg);
      row[half + i] = std::cos(arg);
    }
  }
}

void sinusoidal_embedding(const float* t, std::size_t count, std::size_t dim, float* out) {
  const std::size_t half = dim / 2;
  if (half == 0) return;
  const FloatBatch neg_scale(negative_scale(half));
  alignas(64) float lane_index[kLanes];
  for (std::size_t j = 0; j < kLanes; ++j) lane_index[j] = static_cast<float>(j);
  const FloatBatch iota = FloatBatch::load_aligned(lane_index);
  alignas(64) float sin_buf[kLanes];
  alignas(64) float cos_buf[kLanes];
  for (std::size_t b = 0; b < count; ++b) {
    float* row = out + b * 2 * half;
    const FloatBatch vt(t[b]);
    for (std::size_t i = 0; i < half; i += kLanes) {
      // Lanes past `half` compute harmless extra frequencies and are not stored.
      const FloatBatch index = iota + FloatBatch(static_cast<float>(i));
      const FloatBatch freq = xsimd::exp(index * neg_scale);
      const auto sc = xsimd::sincos(vt * freq);
      if (i + kLanes <= half) {
        sc.first.store_unaligned(row + i);
        sc.second.store_unaligned(row + half + i);
      } else {
        sc.first.store_aligned(sin_buf);
        sc.second.store_aligned(cos_buf);
        std::copy(sin_buf, sin_buf + (half - i), row + i);
        std::copy(cos_buf, cos_buf + (half - i), row + half + i);
      }
    }
  }
}

}  // namespace gendp::kernels
