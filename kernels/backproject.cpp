#include "kernels/backproject.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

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
  // Ray slope times depth: one division per column and per row, none per pixel.
  const float xc = ((static_cast<float>(u) - k.cx) / k.fx) * zc;
  const float yc = ((static_cast<float>(v) - k.cy) / k.fy) * zc;
  const float wx = r[0] * xc + r[1] * yc + r[2] * zc + t[0];
  const float wy = r[3] * xc + r[4] * yc + r[5] * zc + t[1];
  const float wz = r[6] * xc + r[7] * yc + r[8] * zc + t[2];
  const bool ok = d > 0 && inside(wx, wy, wz, p.workspace);
  *x = ok ? wx : 0.0f;
  *y = ok ? wy : 0.0f;
  *z = ok ? wz : 0.0f;
  *valid = ok ? 1 : 0;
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
  const B zero(0.0f), scale(p.depth_scale), cx(k.cx), fx(k.fx);
  const B lo0(box.min[0]), lo1(box.min[1]), lo2(box.min[2]);
  const B hi0(box.max[0]), hi1(box.max[1]), hi2(box.max[2]);
  alignas(64) float dbuf[L];
  for (int v = 0; v < p.height; ++v) {
    const std::int64_t row = static_cast<std::int64_t>(v) * p.width;
    const B ray_y((static_cast<float>(v) - k.cy) / k.fy);
    int u = 0;
    for (; u + L <= p.width; u += L) {
      const std::uint16_t* d = depth + row + u;
      for (int j = 0; j < L; ++j) dbuf[j] = static_cast<float>(d[j]);
      const B draw = B::load_aligned(dbuf);
      const B zc = draw * scale;
      const B xc = div_exact(B(static_cast<float>(u)) + lane - cx, fx) * zc;
      const B yc = ray_y * zc;
      const B wx = B(r[0]) * xc + B(r[1]) * yc + B(r[2]) * zc + B(t[0]);
      const B wy = B(r[3]) * xc + B(r[4]) * yc + B(r[5]) * zc + B(t[1]);
      const B wz = B(r[6]) * xc + B(r[7]) * yc + B(r[8]) * zc + B(t[2]);
      const auto ok = (draw > zero) & (wx >= lo0) & (wx <= hi0) & (wy >= lo1) & (wy <= hi1) &
                      (wz >= lo2) & (wz <= hi2);
      xsimd::select(ok, wx, zero).store_unaligned(x + row + u);
      xsimd::select(ok, wy, zero).store_unaligned(y + row + u);
      xsimd::select(ok, wz, zero).store_unaligned(z + row + u);
      // A bool is stored as the byte 0 or 1, which is exactly the mask format.
      static_assert(sizeof(bool) == 1);
      alignas(64) bool okb[L];
      ok.store_aligned(okb);
      std::memcpy(valid + row + u, okb, L);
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

BackprojectFixedParams prepare_backproject_fixed(const BackprojectParams& p,
                                                 std::int32_t* col_table, std::int32_t* row_table) {
  // Slopes are capped so |col + row| < 2^25 and every product below fits int64 with room.
  constexpr double kQ = 1 << kRayQ;
  constexpr double kLimit = 2 * kMaxRaySlope * kQ;
  BackprojectFixedParams f;
  f.width = p.width;
  f.height = p.height;
  const double fx = p.intrinsics.fx, fy = p.intrinsics.fy;
  const double cx = p.intrinsics.cx, cy = p.intrinsics.cy;
  const float* r = p.cam_to_world.r;
  for (int u = 0; u < p.width; ++u) {
    double s = (u - cx) / fx;
    f.rays_clamped |= !(std::abs(s) <= kMaxRaySlope);
    s = s == s ? std::clamp(s, -kMaxRaySlope, kMaxRaySlope) : 0.0;
    for (int i = 0; i < 3; ++i)
      col_table[i * p.width + u] = round_to_i32(r[i * 3 + 0] * s * kQ, kLimit);
  }
  for (int v = 0; v < p.height; ++v) {
    double s = (v - cy) / fy;
    f.rays_clamped |= !(std::abs(s) <= kMaxRaySlope);
    s = s == s ? std::clamp(s, -kMaxRaySlope, kMaxRaySlope) : 0.0;
    for (int i = 0; i < 3; ++i) {
      const double a = r[i * 3 + 1] * s;
      row_table[i * p.height + v] = round_to_i32((a + r[i * 3 + 2]) * kQ, kLimit);
    }
  }
  f.col = col_table;
  f.row = row_table;
  for (int i = 0; i < 3; ++i) {
    f.t[i] = metres_to_q10mm(p.cam_to_world.t[i]);
    f.box_min[i] = metres_to_q10mm(p.workspace.min[i]);
    f.box_max[i] = metres_to_q10mm(p.workspace.max[i]);
  }
  return f;
}

void backproject_fixed(const BackprojectFixedParams& p, const std::uint16_t* depth, std::int32_t* x,
                       std::int32_t* y, std::int32_t* z, std::uint8_t* valid) {
  constexpr int kShift = kRayQ - kPosQ;
  constexpr std::int64_t kHalf = std::int64_t{1} << (kShift - 1);
  const int w = p.width;
  const std::int32_t* cx = p.col;
  const std::int32_t* cy = p.col + w;
  const std::int32_t* cz = p.col + 2 * w;
  for (int v = 0; v < p.height; ++v) {
    const std::int64_t row = static_cast<std::int64_t>(v) * w;
    const std::int32_t rx = p.row[v], ry = p.row[p.height + v], rz = p.row[2 * p.height + v];
    // Plain integer loop over the row: the compiler vectorises it (no branches, no calls).
    for (int u = 0; u < w; ++u) {
      const std::int64_t i = row + u;
      const std::int64_t d = depth[i];
      // C++20 defines >> on negative values as arithmetic (floor).
      const std::int64_t wx = ((std::int64_t{cx[u] + rx} * d + kHalf) >> kShift) + p.t[0];
      const std::int64_t wy = ((std::int64_t{cy[u] + ry} * d + kHalf) >> kShift) + p.t[1];
      const std::int64_t wz = ((std::int64_t{cz[u] + rz} * d + kHalf) >> kShift) + p.t[2];
      const bool ok = d > 0 && wx >= p.box_min[0] && wx <= p.box_max[0] && wy >= p.box_min[1] &&
                      wy <= p.box_max[1] && wz >= p.box_min[2] && wz <= p.box_max[2];
      x[i] = ok ? static_cast<std::int32_t>(wx) : 0;
      y[i] = ok ? static_cast<std::int32_t>(wy) : 0;
      z[i] = ok ? static_cast<std::int32_t>(wz) : 0;
      valid[i] = ok ? 1 : 0;
    }
  }
}

}  // namespace gendp::kernels
