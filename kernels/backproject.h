#pragma once
// Depth back-projection with workspace crop: one uint16 depth image (depth_scale metres per
// unit; 0 = no reading) → world xyz per pixel + valid mask (depth > 0 and inside the box).
//
// Three paths:
//  - backproject_ref: plain scalar float, the reference.
//  - backproject:     float SIMD. Same operations in the same order as the reference
//                     (the build uses -ffp-contract=off), so results are bit-identical.
//  - backproject_fixed: integer arithmetic only (see the Q formats below), bit-identical on
//                     every platform; within 0.5 mm of the float path out to 2 m (measured
//                     error is ~1e-3 mm; see tests/backproject_test.cpp).
// Invalid pixels get xyz = 0 and valid = 0. width or height 0 is a no-op. Intrinsics must be
// finite with fx, fy != 0 (the caller validates the config at init).
#include <cstdint>

#include "kernels/geometry.h"

namespace gendp::kernels {

struct BackprojectParams {
  int width = 0, height = 0;
  Intrinsics intrinsics;
  Pose cam_to_world;  // the inverse of the recorded world-in-camera extrinsic
  Box3 workspace;
  float depth_scale = 0.001f;  // metres per depth unit (uint16 millimetres)
};

// x, y, z, valid: width*height each, row-major like the image.
void backproject_ref(const BackprojectParams& p, const std::uint16_t* depth, float* x, float* y,
                     float* z, std::uint8_t* valid);
void backproject(const BackprojectParams& p, const std::uint16_t* depth, float* x, float* y,
                 float* z, std::uint8_t* valid);

// Fixed-point formats:
//   ray tables  Q20   the world-frame ray direction split by axis, per column and per row:
//                     col[i][u] = round(R[i][0] * (u - cx) / fx * 2^20)
//                     row[i][v] = round((R[i][1] * (v - cy) / fy + R[i][2]) * 2^20)
//                     so R · ((u - cx) / fx, (v - cy) / fy, 1) = col[.][u] + row[.][v]
//   positions   Q10 mm, i.e. 1/1024 mm: round(metres * 1000 * 2^10)         (int32, ±2 km)
// Per pixel (depth d in mm): world_i = ((col[i][u] + row[i][v]) * d + 2^9) >> 10 + t_i,
// three int32 adds and three 32×32→64 products, saturated to int32. Depth units are
// millimetres (depth_scale must be 0.001).
inline constexpr int kRayQ = 20;
inline constexpr int kPosQ = 10;
inline constexpr double kMaxRaySlope = 8.0;  // |(u - cx) / fx| limit: a 165 degree view

struct BackprojectFixedParams {
  int width = 0, height = 0;
  const std::int32_t* col = nullptr;  // 3 × width: x, y, z components
  const std::int32_t* row = nullptr;  // 3 × height
  std::int32_t t[3] = {};
  std::int32_t box_min[3] = {};
  std::int32_t box_max[3] = {};
  // Set by prepare when some pixel's ray slope |(u - cx) / fx| or |(v - cy) / fy| exceeded
  // kMaxRaySlope and was clamped: the camera is outside what the Q formats cover, and the
  // caller must reject the config at init.
  bool rays_clamped = false;
};

// Metres → Q10 mm, rounded to nearest (ties away from zero) and saturated to int32.
std::int32_t metres_to_q10mm(double metres);
inline double q10mm_to_metres(std::int32_t q) {
  return q / (1000.0 * (1 << kPosQ));
}

// Fills the caller's tables (3 × width and 3 × height int32 entries) and the Q constants
// from the float parameters. Done once at init in double with round-to-nearest and no FMA
// contraction (the build's -ffp-contract=off), so the tables are the same on every
// IEEE-754 platform.
BackprojectFixedParams prepare_backproject_fixed(const BackprojectParams& p,
                                                 std::int32_t* col_table, std::int32_t* row_table);

// x, y, z in Q10 mm.
void backproject_fixed(const BackprojectFixedParams& p, const std::uint16_t* depth, std::int32_t* x,
                       std::int32_t* y, std::int32_t* z, std::uint8_t* valid);

}  // namespace gendp::kernels
