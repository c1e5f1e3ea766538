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
//   ray tables  Q20   ax[u] = round((u - cx) / fx * 2^20), ay[v] likewise (int32)
//   rotation    Q30   round(r * 2^30)                                      (int32)
//   positions   Q10 mm, i.e. 1/1024 mm: round(metres * 1000 * 2^10)         (int32, ±2 km)
// Per pixel: camera xyz = (a * z_mm + 2^9) >> 10 (Q10 mm); world = (R·p + 2^29) >> 30 + t,
// all products in int64 (no overflow for any uint16 depth and |r| <= 1). Depth units are
// millimetres (depth_scale must be 0.001).
inline constexpr int kRayQ = 20;
inline constexpr int kRotQ = 30;
inline constexpr int kPosQ = 10;

struct BackprojectFixedParams {
  int width = 0, height = 0;
  const std::int32_t* ax = nullptr;  // width entries
  const std::int32_t* ay = nullptr;  // height entries
  std::int32_t r[9] = {};
  std::int32_t t[3] = {};
  std::int32_t box_min[3] = {};
  std::int32_t box_max[3] = {};
  // Set by prepare when some pixel's ray slope |(u - cx) / fx| or |(v - cy) / fy| exceeded
  // kMaxRaySlope and was clamped: the camera is outside what the Q formats cover, and the
  // caller must reject the config at init.
  bool rays_clamped = false;
};

inline constexpr double kMaxRaySlope = 8.0;  // a 165 degree field of view

// Metres → Q10 mm, rounded to nearest (ties away from zero) and saturated to int32.
std::int32_t metres_to_q10mm(double metres);
inline double q10mm_to_metres(std::int32_t q) { return q / (1000.0 * (1 << kPosQ)); }

// Fills the caller's tables (width and height int32 entries) and the Q constants from the
// float parameters. Done once at init; uses double and round-to-nearest only, so the tables
// are the same on every IEEE-754 platform.
BackprojectFixedParams prepare_backproject_fixed(const BackprojectParams& p, std::int32_t* ax_table,
                                                 std::int32_t* ay_table);

// x, y, z in Q10 mm.
void backproject_fixed(const BackprojectFixedParams& p, const std::uint16_t* depth, std::int32_t* x,
                       std::int32_t* y, std::int32_t* z, std::uint8_t* valid);

}  // namespace gendp::kernels
