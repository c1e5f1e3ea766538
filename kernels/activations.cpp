#include "kernels/activations.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

constexpr std::size_t kLanes = kFloatLanes;
constexpr float kSoftplusThreshold = 20.0f;
constexpr float kInvSqrt2 = 0.70710678118654752440f;

// Applies op (FloatBatch -> FloatBatch) to n floats; the tail goes through a padded batch
// (padding value `pad`) so every element is computed by the same SIMD code.
template <class Op>
void map(const float* x, float* y, std::size_t n, float pad, Op op) {
  const std::size_t n1 = n - n % kLanes;
  for (std::size_t i = 0; i < n1; i += kLanes) {
    op(FloatBatch::load_unaligned(x + i)).store_unaligned(y + i);
  }
  if (n1 == n) return;
  alignas(64) float buf[kLanes];
  const std::size_t tail = n - n1;
  std::copy(x + n1, x + n, buf);
  std::fill(buf + tail, buf + kLanes, pad);
  op(FloatBatch::load_aligned(buf)).store_aligned(buf);
  std::copy(buf, buf + tail, y + n1);
}

float mish_scalar(float x) {
  const float sp = x > kSoftplusThreshold ? x : std::log1p(std::exp(x));
  return x * std::tanh(sp);
}

float gelu_scalar(float x) {
  return 0.5f * x * (1.0f + std::erf(x * kInvSqrt2));
}

float row_max(const float* x, std::size_t n) {
  const std::size_t n1 = n - n % kLanes;
  float m = -std::numeric_limits<float>::infinity();
  if (n1 != 0) {
    FloatBatch vm = FloatBatch::load_unaligned(x);
    for (std::size_t i = kLanes; i < n1; i += kLanes) {
      vm = xsimd::max(vm, FloatBatch::load_unaligned(x + i));
    }
    alignas(64) float lanes[kLanes];
    vm.store_aligned(lanes);
    for (std::size_t j = 0; j < kLanes; ++j) m = std::max(m, lanes[j]);
  }
  for (std::size_t i = n1; i < n; ++i) m = std::max(m, x[i]);
  return m;
}

}  // namespace

void relu_ref(const float* x, float* y, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) y[i] = (x[i] > 0.0f || std::isnan(x[i])) ? x[i] : 0.0f;
}

void relu(const float* x, float* y, std::size_t n) {
  const FloatBatch zero(0.0f);
  map(x, y, n, 0.0f,
      [&](const FloatBatch& v) { return xsimd::select((v > zero) || xsimd::isnan(v), v, zero); });
}

void mish_ref(const float* x, float* y, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) y[i] = mish_scalar(x[i]);
}

void mish(const float* x, float* y, std::size_t n) {
  const FloatBatch threshold(kSoftplusThreshold), two(2.0f);
  map(x, y, n, 0.0f, [&](const FloatBatch& v) {
    // tanh(log1p(e)) = ((1+e)² - 1) / ((1+e)² + 1) = n / (n + 2), n = e (e + 2).
    const FloatBatch e = xsimd::exp(xsimd::min(v, threshold));
    const FloatBatch num = e * (e + two);
    return xsimd::select(v > threshold, v, v * div_exact(num, num + two));
  });
}

void gelu_ref(const float* x, float* y, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) y[i] = gelu_scalar(x[i]);
}

void gelu(const float* x, float* y, std::size_t n) {
  const FloatBatch half(0.5f), one(1.0f), inv_sqrt2(kInvSqrt2);
  map(x, y, n, 0.0f,
      [&](const FloatBatch& v) { return half * v * (one + xsimd::erf(v * inv_sqrt2)); });
}

void softmax_rows_ref(std::size_t rows, std::size_t cols, const float* x, float* y) {
  for (std::size_t r = 0; r < rows; ++r) {
    const float* xr = x + r * cols;
    float* yr = y + r * cols;
    float m = -std::numeric_limits<float>::infinity();
    for (std::size_t c = 0; c < cols; ++c) m = std::max(m, xr[c]);
    float sum = 0.0f;
    for (std::size_t c = 0; c < cols; ++c) {
      yr[c] = std::exp(xr[c] - m);
      sum += yr[c];
    }
    for (std::size_t c = 0; c < cols; ++c) yr[c] = yr[c] / sum;
  }
}

void softmax_rows(std::size_t rows, std::size_t cols, const float* x, float* y) {
  const float neg_inf = -std::numeric_limits<float>::infinity();
  for (std::size_t r = 0; r < rows; ++r) {
    const float* xr = x + r * cols;
    float* yr = y + r * cols;
    const FloatBatch vm(row_max(xr, cols));
    // exp(x - max) into y; padding lanes hold -inf and contribute exp(-inf) = 0.
    FloatBatch vsum(0.0f);
    map(xr, yr, cols, neg_inf, [&](const FloatBatch& v) {
      const FloatBatch e = xsimd::exp(v - vm);
      vsum += e;
      return e;
    });
    const FloatBatch inv(1.0f / xsimd::hadd(vsum));
    map(yr, yr, cols, 0.0f, [&](const FloatBatch& v) { return v * inv; });
  }
}

}  // namespace gendp::kernels
