#include "kernels/ball_query.h"

#include <algorithm>
#include <cmath>

#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

// Pads the slots after `found` and records the count.
inline void finish(BallQueryPadding padding, int nsample, int found, std::int32_t* row,
                   std::int32_t* count) {
  const std::int32_t fill = padding == BallQueryPadding::kMinusOne ? -1 : (found > 0 ? row[0] : 0);
  for (int s = found; s < nsample; ++s) row[s] = fill;
  if (count) *count = found;
}

inline std::int64_t clamp_delta(std::int64_t d) {
  return std::clamp<std::int64_t>(d, -kBallQueryMaxDelta, kBallQueryMaxDelta);
}

inline std::int64_t fixed_radius_sq(std::int32_t r) {
  const std::int64_t c = std::clamp<std::int64_t>(r, 0, kBallQueryMaxDelta);
  return r > 0 ? c * c : 0;
}

}  // namespace

void ball_query_ref(const BallQueryParams& p, PointsView points, PointsView centroids,
                    std::int32_t* idx, std::int32_t* count) {
  if (p.nsample <= 0) return;
  const float r2 = p.radius > 0.0f ? p.radius * p.radius : 0.0f;  // NaN -> 0: nothing found
  for (std::int64_t c = 0; c < centroids.n; ++c) {
    std::int32_t* row = idx + c * p.nsample;
    const float cx = centroids.x[c], cy = centroids.y[c], cz = centroids.z[c];
    int found = 0;
    for (std::int64_t i = 0; i < points.n && found < p.nsample; ++i) {
      const float dx = points.x[i] - cx, dy = points.y[i] - cy, dz = points.z[i] - cz;
      if (dx * dx + dy * dy + dz * dz < r2) row[found++] = static_cast<std::int32_t>(i);
    }
    finish(p.padding, p.nsample, found, row, count ? count + c : nullptr);
  }
}

void ball_query(const BallQueryParams& p, PointsView points, PointsView centroids,
                std::int32_t* idx, std::int32_t* count) {
  using B = FloatBatch;
  constexpr std::int64_t L = static_cast<std::int64_t>(kFloatLanes);
  if (p.nsample <= 0) return;
  const float r2 = p.radius > 0.0f ? p.radius * p.radius : 0.0f;
  const B vr2(r2);
  alignas(64) bool hit[L];
  for (std::int64_t c = 0; c < centroids.n; ++c) {
    std::int32_t* row = idx + c * p.nsample;
    const float cx = centroids.x[c], cy = centroids.y[c], cz = centroids.z[c];
    const B bx(cx), by(cy), bz(cz);
    int found = 0;
    std::int64_t i = 0;
    for (; i + L <= points.n && found < p.nsample; i += L) {
      const B dx = B::load_unaligned(points.x + i) - bx;
      const B dy = B::load_unaligned(points.y + i) - by;
      const B dz = B::load_unaligned(points.z + i) - bz;
      const auto in = dx * dx + dy * dy + dz * dz < vr2;
      if (!xsimd::any(in)) continue;
      in.store_aligned(hit);
      for (std::int64_t j = 0; j < L && found < p.nsample; ++j) {
        if (hit[j]) row[found++] = static_cast<std::int32_t>(i + j);
      }
    }
    for (; i < points.n && found < p.nsample; ++i) {
      const float dx = points.x[i] - cx, dy = points.y[i] - cy, dz = points.z[i] - cz;
      if (dx * dx + dy * dy + dz * dz < r2) row[found++] = static_cast<std::int32_t>(i);
    }
    finish(p.padding, p.nsample, found, row, count ? count + c : nullptr);
  }
}

std::int32_t to_ball_query_units(float metres) {
  constexpr double kLimit = 1073741824.0;  // 2^30
  const double v = static_cast<double>(metres) * kBallQueryUnitsPerMetre;
  if (!(v == v)) return static_cast<std::int32_t>(kLimit);
  return static_cast<std::int32_t>(std::llround(std::clamp(v, -kLimit, kLimit)));
}

void ball_query_fixed_ref(const BallQueryFixedParams& p, FixedPointsView points,
                          FixedPointsView centroids, std::int32_t* idx, std::int32_t* count) {
  if (p.nsample <= 0) return;
  const std::int64_t r2 = fixed_radius_sq(p.radius);
  for (std::int64_t c = 0; c < centroids.n; ++c) {
    std::int32_t* row = idx + c * p.nsample;
    int found = 0;
    for (std::int64_t i = 0; i < points.n && found < p.nsample; ++i) {
      const std::int64_t dx = clamp_delta(std::int64_t{points.x[i]} - centroids.x[c]);
      const std::int64_t dy = clamp_delta(std::int64_t{points.y[i]} - centroids.y[c]);
      const std::int64_t dz = clamp_delta(std::int64_t{points.z[i]} - centroids.z[c]);
      if (dx * dx + dy * dy + dz * dz < r2) row[found++] = static_cast<std::int32_t>(i);
    }
    finish(p.padding, p.nsample, found, row, count ? count + c : nullptr);
  }
}

void ball_query_fixed(const BallQueryFixedParams& p, FixedPointsView points,
                      FixedPointsView centroids, std::int32_t* idx, std::int32_t* count) {
  using I = xsimd::batch<std::int32_t>;
  constexpr std::int64_t L = static_cast<std::int64_t>(I::size);
  if (p.nsample <= 0) return;
  const std::int64_t r2_64 = fixed_radius_sq(p.radius);
  const I vr2(static_cast<std::int32_t>(r2_64));  // <= 26000^2, fits int32
  const I lo(-kBallQueryMaxDelta), hi(kBallQueryMaxDelta);
  alignas(64) bool hit[L];
  for (std::int64_t c = 0; c < centroids.n; ++c) {
    std::int32_t* row = idx + c * p.nsample;
    const I bx(centroids.x[c]), by(centroids.y[c]), bz(centroids.z[c]);
    int found = 0;
    std::int64_t i = 0;
    for (; i + L <= points.n && found < p.nsample; i += L) {
      // |coordinates| <= 2^30, so the int32 differences cannot overflow.
      const I dx = xsimd::min(xsimd::max(I::load_unaligned(points.x + i) - bx, lo), hi);
      const I dy = xsimd::min(xsimd::max(I::load_unaligned(points.y + i) - by, lo), hi);
      const I dz = xsimd::min(xsimd::max(I::load_unaligned(points.z + i) - bz, lo), hi);
      const auto in = dx * dx + dy * dy + dz * dz < vr2;
      if (!xsimd::any(in)) continue;
      in.store_aligned(hit);
      for (std::int64_t j = 0; j < L && found < p.nsample; ++j) {
        if (hit[j]) row[found++] = static_cast<std::int32_t>(i + j);
      }
    }
    for (; i < points.n && found < p.nsample; ++i) {
      const std::int64_t dx = clamp_delta(std::int64_t{points.x[i]} - centroids.x[c]);
      const std::int64_t dy = clamp_delta(std::int64_t{points.y[i]} - centroids.y[c]);
      const std::int64_t dz = clamp_delta(std::int64_t{points.z[i]} - centroids.z[c]);
      if (dx * dx + dy * dy + dz * dz < r2_64) row[found++] = static_cast<std::int32_t>(i);
    }
    finish(p.padding, p.nsample, found, row, count ? count + c : nullptr);
  }
}

}  // namespace gendp::kernels
