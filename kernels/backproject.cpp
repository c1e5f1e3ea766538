#include "kernels/backproject.h"

#include <cmath>
#include <cstdint>

#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

inline bool inside(float x, float y, float z, const Box3& b) {
  return x >= b.min[0] && x <= b.max[0] && y >= b.min[1] && y <= b.max[1] && z >= b.min[2] &&
         z <= b.max[2];
}

// One pixel, in the operation order both float paths share.
inline void backproject_pixel(const BackprojectParams& p, int u, int v, std::uint16_t d, float* x,
                              float* y, float* z, std::uint8_t* valid) {
  const Intrinsics& k = p.intrinsics;
  const float* r = p.cam_to_world.r;
  const float* t = p.cam_to_world.t;
  const float zc = static_cast<float>(d) * p.depth_scale;
  const float xc = (static_cast<float>(u) - k.cx) * zc / k.fx;
  const float yc = (static_cast<float>(v) - k.cy) * zc / k.fy;
  const float wx = r[0] * xc + r[1] * yc + r[2] * zc + t[0];
  const float wy = r[3] * xc + r[4] * yc + r[5] * zc + t[1];
  const float wz = r[6] * xc + r[7] * yc + r[8] * zc + t[2];
  const bool ok = d > 0 && inside(wx, wy, wz, p.workspace);
  *x = ok ? wx : 0.0f;
  *y = ok ? wy : 0.0f;
  *z = ok ? wz : 0.0f;
  *valid = ok ? 1 : 0;
}

std::int32_t saturate_i32(std::int64_t v) {
  if (v > INT32_MAX) return INT32_MAX;
  if (v < INT32_MIN) return INT32_MIN;
  return static_cast<std::int32_t>(v);
}

std::int32_t round_to_i32(double v, double limit) {
  if (!(v == v)) return 0;  // NaN
  if (v > limit) v = limit;
  if (v < -limit) v = -limit;
  return static_cast<std::int32_t>(std::llround(v));
}

}  // namespace

void backproject_ref(const BackprojectParams& p, const std::uint16_t* depth, float* x, float* y,
                     float* z, std::uint8_t* valid) {
  for (int v = 0; v < p.height; ++v) {
    for (int u = 0; u < p.width; ++u) {
      const std::int64_t i = static_cast<std::int64_t>(v) * p.width + u;
      backproject_pixel(p, u, v, depth[i], x + i, y + i, z + i, valid + i);
    }
  }
}

void backproject(const BackprojectParams& p, const std::uint16_t* depth, float* x, float* y,
                 float* z, std::uint8_t* valid) {
  using B = FloatBatch;
  constexpr int L = static_cast<int>(kFloatLanes);
  const Intrinsics& k = p.intrinsics;
  const float* r = p.cam_to_world.r;
  const float* t = p.cam_to_world.t;
  const Box3& box = p.workspace;
  alignas(64) float iota[L];
  for (int j = 0; j < L; ++j) iota[j] = static_cast<float>(j);
  const B lane = B::load_aligned(iota);
  const B zero(0.0f), scale(p.depth_scale), cx(k.cx), cy(k.cy), fx(k.fx), fy(k.fy);
  const B lo0(box.min[0]), lo1(box.min[1]), lo2(box.min[2]);
  const B hi0(box.max[0]), hi1(box.max[1]), hi2(box.max[2]);
  alignas(64) float dbuf[L];
  for (int v = 0; v < p.height; ++v) {
    const std::int64_t row = static_cast<std::int64_t>(v) * p.width;
    const B yrow = (B(static_cast<float>(v)) - cy);
    int u = 0;
    for (; u + L <= p.width; u += L) {
      const std::uint16_t* d = depth + row + u;
      for (int j = 0; j < L; ++j) dbuf[j] = static_cast<float>(d[j]);
      const B draw = B::load_aligned(dbuf);
      const B zc = draw * scale;
      const B xc = (B(static_cast<float>(u)) + lane - cx) * zc / fx;
      const B yc = yrow * zc / fy;
      const B wx = B(r[0]) * xc + B(r[1]) * yc + B(r[2]) * zc + B(t[0]);
      const B wy = B(r[3]) * xc + B(r[4]) * yc + B(r[5]) * zc + B(t[1]);
      const B wz = B(r[6]) * xc + B(r[7]) * yc + B(r[8]) * zc + B(t[2]);
      const auto ok = (draw > zero) & (wx >= lo0) & (wx <= hi0) & (wy >= lo1) & (wy <= hi1) &
                      (wz >= lo2) & (wz <= hi2);
      xsimd::select(ok, wx, zero).store_unaligned(x + row + u);
      xsimd::select(ok, wy, zero).store_unaligned(y + row + u);
      xsimd::select(ok, wz, zero).store_unaligned(z + row + u);
      alignas(64) bool okb[L];
      ok.store_aligned(okb);
      for (int j = 0; j < L; ++j) valid[row + u + j] = okb[j] ? 1 : 0;
    }
    for (; u < p.width; ++u) {
      const std::int64_t i = row + u;
      backproject_pixel(p, u, v, depth[i], x + i, y + i, z + i, valid + i);
    }
  }
}

std::int32_t metres_to_q10mm(double metres) {
  return round_to_i32(metres * 1000.0 * (1 << kPosQ), 2147483647.0);
}

BackprojectFixedParams prepare_backproject_fixed(const BackprojectParams& p, std::int32_t* ax_table,
                                                 std::int32_t* ay_table) {
  // |ray slope| is capped at 8 (a 165 degree field of view) so the int64 products below
  // cannot overflow.
  constexpr double kRayLimit = kMaxRaySlope * (1 << kRayQ);
  BackprojectFixedParams f;
  f.width = p.width;
  f.height = p.height;
  const double fx = p.intrinsics.fx, fy = p.intrinsics.fy;
  const double cx = p.intrinsics.cx, cy = p.intrinsics.cy;
  for (int u = 0; u < p.width; ++u) {
    const double a = (u - cx) / fx * (1 << kRayQ);
    f.rays_clamped |= !(std::abs(a) <= kRayLimit);
    ax_table[u] = round_to_i32(a, kRayLimit);
  }
  for (int v = 0; v < p.height; ++v) {
    const double a = (v - cy) / fy * (1 << kRayQ);
    f.rays_clamped |= !(std::abs(a) <= kRayLimit);
    ay_table[v] = round_to_i32(a, kRayLimit);
  }
  f.ax = ax_table;
  f.ay = ay_table;
  for (int i = 0; i < 9; ++i) {
    f.r[i] = round_to_i32(static_cast<double>(p.cam_to_world.r[i]) * (1 << kRotQ), 2.0 * (1 << kRotQ) - 1);
  }
  for (int i = 0; i < 3; ++i) {
    f.t[i] = metres_to_q10mm(p.cam_to_world.t[i]);
    f.box_min[i] = metres_to_q10mm(p.workspace.min[i]);
    f.box_max[i] = metres_to_q10mm(p.workspace.max[i]);
  }
  return f;
}

void backproject_fixed(const BackprojectFixedParams& p, const std::uint16_t* depth, std::int32_t* x,
                       std::int32_t* y, std::int32_t* z, std::uint8_t* valid) {
  constexpr std::int64_t kHalfRay = std::int64_t{1} << (kRayQ - kPosQ - 1);
  constexpr std::int64_t kHalfRot = std::int64_t{1} << (kRotQ - 1);
  const std::int64_t r0 = p.r[0], r1 = p.r[1], r2 = p.r[2], r3 = p.r[3], r4 = p.r[4];
  const std::int64_t r5 = p.r[5], r6 = p.r[6], r7 = p.r[7], r8 = p.r[8];
  for (int v = 0; v < p.height; ++v) {
    const std::int64_t row = static_cast<std::int64_t>(v) * p.width;
    const std::int64_t ay = p.ay[v];
    for (int u = 0; u < p.width; ++u) {
      const std::int64_t i = row + u;
      const std::int64_t d = depth[i];
      // Camera frame, Q10 mm. C++20 defines >> on negative values as arithmetic.
      const std::int64_t xc = (p.ax[u] * d + kHalfRay) >> (kRayQ - kPosQ);
      const std::int64_t yc = (ay * d + kHalfRay) >> (kRayQ - kPosQ);
      const std::int64_t zc = d << kPosQ;
      const std::int32_t wx = saturate_i32(((r0 * xc + r1 * yc + r2 * zc + kHalfRot) >> kRotQ) + p.t[0]);
      const std::int32_t wy = saturate_i32(((r3 * xc + r4 * yc + r5 * zc + kHalfRot) >> kRotQ) + p.t[1]);
      const std::int32_t wz = saturate_i32(((r6 * xc + r7 * yc + r8 * zc + kHalfRot) >> kRotQ) + p.t[2]);
      const bool ok = d > 0 && wx >= p.box_min[0] && wx <= p.box_max[0] && wy >= p.box_min[1] &&
                      wy <= p.box_max[1] && wz >= p.box_min[2] && wz <= p.box_max[2];
      x[i] = ok ? wx : 0;
      y[i] = ok ? wy : 0;
      z[i] = ok ? wz : 0;
      valid[i] = ok ? 1 : 0;
    }
  }
}

}  // namespace gendp::kernels
