#include "kernels/norm.h"

#include <cmath>

#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

constexpr std::size_t kLanes = kFloatLanes;

bool eps_valid(float eps) {
  return eps >= 0.0f;
}  // false for NaN too

struct Moments {
  double mean;
  double rstd;
};

Moments moments_ref(const float* x, std::size_t n, float eps) {
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += x[i];
  const double mean = sum / static_cast<double>(n);
  double sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = x[i] - mean;
    sq += d * d;
  }
  const double var = sq / static_cast<double>(n);
  return {mean, 1.0 / std::sqrt(var + static_cast<double>(eps))};
}

struct MomentsF {
  float mean;
  float rstd;
};

// Two-pass mean / biased variance of n contiguous floats, four SIMD accumulators each.
MomentsF moments(const float* x, std::size_t n, float eps) {
  const std::size_t n4 = n - n % (4 * kLanes);
  const std::size_t n1 = n - n % kLanes;
  FloatBatch s0(0.0f), s1(0.0f), s2(0.0f), s3(0.0f);
  std::size_t i = 0;
  for (; i < n4; i += 4 * kLanes) {
    s0 += FloatBatch::load_unaligned(x + i);
    s1 += FloatBatch::load_unaligned(x + i + kLanes);
    s2 += FloatBatch::load_unaligned(x + i + 2 * kLanes);
    s3 += FloatBatch::load_unaligned(x + i + 3 * kLanes);
  }
  for (; i < n1; i += kLanes) s0 += FloatBatch::load_unaligned(x + i);
  float sum = xsimd::hadd((s0 + s1) + (s2 + s3));
  for (; i < n; ++i) sum += x[i];
  const float mean = sum / static_cast<float>(n);

  const FloatBatch vm(mean);
  FloatBatch q0(0.0f), q1(0.0f), q2(0.0f), q3(0.0f);
  i = 0;
  for (; i < n4; i += 4 * kLanes) {
    const FloatBatch d0 = FloatBatch::load_unaligned(x + i) - vm;
    const FloatBatch d1 = FloatBatch::load_unaligned(x + i + kLanes) - vm;
    const FloatBatch d2 = FloatBatch::load_unaligned(x + i + 2 * kLanes) - vm;
    const FloatBatch d3 = FloatBatch::load_unaligned(x + i + 3 * kLanes) - vm;
    q0 = xsimd::fma(d0, d0, q0);
    q1 = xsimd::fma(d1, d1, q1);
    q2 = xsimd::fma(d2, d2, q2);
    q3 = xsimd::fma(d3, d3, q3);
  }
  for (; i < n1; i += kLanes) {
    const FloatBatch d = FloatBatch::load_unaligned(x + i) - vm;
    q0 = xsimd::fma(d, d, q0);
  }
  float sq = xsimd::hadd((q0 + q1) + (q2 + q3));
  for (; i < n; ++i) {
    const float d = x[i] - mean;
    sq += d * d;
  }
  const float var = sq / static_cast<float>(n);
  return {mean, 1.0f / std::sqrt(var + eps)};
}

// y[i] = (x[i] - mean) · scale + shift over n values (constant scale and shift).
void apply_constant(const float* x, std::size_t n, float mean, float scale, float shift, float* y) {
  const FloatBatch vm(mean), vs(scale), vb(shift);
  const std::size_t n1 = n - n % kLanes;
  std::size_t i = 0;
  for (; i < n1; i += kLanes) {
    const FloatBatch d = FloatBatch::load_unaligned(x + i) - vm;
    xsimd::fma(d, vs, vb).store_unaligned(y + i);
  }
  for (; i < n; ++i) y[i] = std::fma(x[i] - mean, scale, shift);
}

}  // namespace

bool group_norm_ref(std::size_t groups, std::size_t channels, std::size_t length, const float* x,
                    const float* gamma, const float* beta, float* y, float eps) {
  if (groups == 0 || channels % groups != 0 || !eps_valid(eps)) return false;
  const std::size_t per_group = channels / groups;
  for (std::size_t g = 0; g < groups && length != 0 && per_group != 0; ++g) {
    const float* xg = x + g * per_group * length;
    const Moments m = moments_ref(xg, per_group * length, eps);
    for (std::size_t cg = 0; cg < per_group; ++cg) {
      const std::size_t c = g * per_group + cg;
      const double w = gamma ? gamma[c] : 1.0;
      const double b = beta ? beta[c] : 0.0;
      for (std::size_t l = 0; l < length; ++l) {
        const std::size_t idx = c * length + l;
        y[idx] = static_cast<float>((x[idx] - m.mean) * m.rstd * w + b);
      }
    }
  }
  return true;
}

bool group_norm(std::size_t groups, std::size_t channels, std::size_t length, const float* x,
                const float* gamma, const float* beta, float* y, float eps) {
  if (groups == 0 || channels % groups != 0 || !eps_valid(eps)) return false;
  if (channels == 0 || length == 0) return true;
  const std::size_t per_group = channels / groups;
  for (std::size_t g = 0; g < groups; ++g) {
    const std::size_t c0 = g * per_group;
    const MomentsF m = moments(x + c0 * length, per_group * length, eps);
    for (std::size_t c = c0; c < c0 + per_group; ++c) {
      const float scale = gamma ? m.rstd * gamma[c] : m.rstd;
      const float shift = beta ? beta[c] : 0.0f;
      apply_constant(x + c * length, length, m.mean, scale, shift, y + c * length);
    }
  }
  return true;
}

bool layer_norm_ref(std::size_t rows, std::size_t dim, const float* x, const float* gamma,
                    const float* beta, float* y, float eps) {
  if (!eps_valid(eps)) return false;
  if (dim == 0) return true;
  for (std::size_t r = 0; r < rows; ++r) {
    const float* xr = x + r * dim;
    float* yr = y + r * dim;
    const Moments m = moments_ref(xr, dim, eps);
    for (std::size_t d = 0; d < dim; ++d) {
      const double w = gamma ? gamma[d] : 1.0;
      const double b = beta ? beta[d] : 0.0;
      yr[d] = static_cast<float>((xr[d] - m.mean) * m.rstd * w + b);
    }
  }
  return true;
}

bool layer_norm(std::size_t rows, std::size_t dim, const float* x, const float* gamma,
                const float* beta, float* y, float eps) {
  if (!eps_valid(eps)) return false;
  if (dim == 0) return true;
  const std::size_t n1 = dim - dim % kLanes;
  for (std::size_t r = 0; r < rows; ++r) {
    const float* xr = x + r * dim;
    float* yr = y + r * dim;
    const MomentsF m = moments(xr, dim, eps);
    const FloatBatch vm(m.mean), vs(m.rstd);
    std::size_t d = 0;
    for (; d < n1; d += kLanes) {
      FloatBatch v = (FloatBatch::load_unaligned(xr + d) - vm) * vs;
      if (gamma) v = v * FloatBatch::load_unaligned(gamma + d);
      if (beta) v = v + FloatBatch::load_unaligned(beta + d);
      v.store_unaligned(yr + d);
    }
    for (; d < dim; ++d) {
      float v = (xr[d] - m.mean) * m.rstd;
      if (gamma) v = v * gamma[d];
      if (beta) v = v + beta[d];
      yr[d] = v;
    }
  }
  return true;
}

}  // namespace gendp::kernels
