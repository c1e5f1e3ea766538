#include "kernels/group_max.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

constexpr std::size_t kLanes = kFloatLanes;

// NaN-propagating scalar max of a row, starting from m.
float scalar_max(const float* x, std::size_t n, float m) {
  for (std::size_t i = 0; i < n; ++i) {
    if (x[i] > m || std::isnan(x[i])) m = x[i];
    if (std::isnan(m)) return m;
  }
  return m;
}

struct RowMax {
  FloatBatch max;
  bool has_nan;
};

// Lane-wise max of the first n1 (a multiple of kLanes, >= kLanes) values, and whether any
// of them is NaN (xsimd::max need not propagate NaN, so it is tracked separately).
RowMax row_batch_max(const float* x, std::size_t n1) {
  FloatBatch vm = FloatBatch::load_unaligned(x);
  auto nan = xsimd::isnan(vm);
  for (std::size_t i = kLanes; i < n1; i += kLanes) {
    const FloatBatch v = FloatBatch::load_unaligned(x + i);
    vm = xsimd::max(vm, v);
    nan = nan || xsimd::isnan(v);
  }
  return {vm, xsimd::any(nan)};
}

// Four NaN-free batches folded into one whose 128-bit groups each hold partial maxima
// [a, b, c, d] (zip_lo/zip_hi interleave within 128-bit groups on every xsimd target).
FloatBatch fold4_max(const FloatBatch& a, const FloatBatch& b, const FloatBatch& c,
                     const FloatBatch& d) {
  const FloatBatch ac = xsimd::max(xsimd::zip_lo(a, c), xsimd::zip_hi(a, c));
  const FloatBatch bd = xsimd::max(xsimd::zip_lo(b, d), xsimd::zip_hi(b, d));
  return xsimd::max(xsimd::zip_lo(ac, bd), xsimd::zip_hi(ac, bd));
}

// out[j] = max over the 128-bit groups of slot j.
void max_groups(const FloatBatch& folded, float* out) {
  alignas(64) float f[kLanes];
  folded.store_aligned(f);
  for (std::size_t j = 0; j < 4; ++j) {
    float m = f[j];
    for (std::size_t g = 4; g < kLanes; g += 4) m = std::max(m, f[g + j]);
    out[j] = m;
  }
}

}  // namespace

void group_max_ref(std::size_t channels, std::size_t groups, std::size_t samples, const float* x,
                   float* out) {
  const std::size_t rows = channels * groups;
  for (std::size_t r = 0; r < rows; ++r) {
    out[r] = scalar_max(x + r * samples, samples, -std::numeric_limits<float>::infinity());
  }
}

void group_max(std::size_t channels, std::size_t groups, std::size_t samples, const float* x,
               float* out) {
  const std::size_t rows = channels * groups;
  const float neg_inf = -std::numeric_limits<float>::infinity();
  if (samples < kLanes) {
    for (std::size_t r = 0; r < rows; ++r) out[r] = scalar_max(x + r * samples, samples, neg_inf);
    return;
  }
  const std::size_t n1 = samples - samples % kLanes;
  std::size_t r = 0;
  // Four rows at a time: per-row batch maxima, folded into one batch and reduced together.
  for (; r + 4 <= rows; r += 4) {
    FloatBatch vm[4];
    bool has_nan[4];
    for (std::size_t q = 0; q < 4; ++q) {
      const RowMax m = row_batch_max(x + (r + q) * samples, n1);
      vm[q] = m.max;
      has_nan[q] = m.has_nan;
    }
    float folded[4];
    max_groups(fold4_max(vm[0], vm[1], vm[2], vm[3]), folded);
    for (std::size_t q = 0; q < 4; ++q) {
      const float* xr = x + (r + q) * samples;
      out[r + q] = has_nan[q] ? std::numeric_limits<float>::quiet_NaN()
                              : scalar_max(xr + n1, samples - n1, folded[q]);
    }
  }
  for (; r < rows; ++r) {
    const float* xr = x + r * samples;
    const RowMax m = row_batch_max(xr, n1);
    if (m.has_nan) {
      out[r] = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    float folded[4];
    max_groups(fold4_max(m.max, m.max, m.max, m.max), folded);
    out[r] = scalar_max(xr + n1, samples - n1, folded[0]);
  }
}

}  // namespace gendp::kernels
