#pragma once
// Ball query with PointNet++ semantics: for each centroid, the first `nsample` points in
// index order whose squared distance is strictly below radius².
//
// Padding when fewer than nsample are found (spec §4; a checkpoint reproduces only with the
// padding it was trained with):
//   kRepeatFirst  classic PointNet++: empty slots repeat the first index found;
//   kMinusOne     PyTorch3D (the authors' GenDP code): empty slots are -1.
// Edge cases (documented results, all paths):
//   nsample <= 0 or m = 0        -> no-op;
//   nothing found (n = 0, radius <= 0 or NaN, no point near)
//                                -> kRepeatFirst: every slot 0 (as the classic CUDA kernel,
//                                   which zero-initialises); kMinusOne: every slot -1;
//   nsample > n                  -> at most n found, the rest padded;
//   non-finite points/centroids  -> never within the radius.
// idx is m × nsample; count (optional, may be null) gets the number found per centroid.
//
// Float: ball_query_ref (scalar) and ball_query (SIMD over points) give identical indices.
// Fixed point: integer coordinates (kBallQueryUnitsPerMetre = 16000, i.e. 1/16 mm) and
// integer squared distances. Per-axis differences saturate at kBallQueryMaxDelta units so
// the squared distance fits int32 in the SIMD path; coordinates must lie within ±2^30 units
// and the radius is clamped to kBallQueryMaxDelta (1.625 m). Both fixed paths give identical
// indices on every platform.
#include <cstdint>

#include "kernels/geometry.h"

namespace gendp::kernels {

enum class BallQueryPadding : std::uint8_t { kRepeatFirst, kMinusOne };

struct BallQueryParams {
  float radius = 0.04f;
  int nsample = 32;
  BallQueryPadding padding = BallQueryPadding::kRepeatFirst;
};

void ball_query_ref(const BallQueryParams& p, PointsView points, PointsView centroids,
                    std::int32_t* idx, std::int32_t* count);
void ball_query(const BallQueryParams& p, PointsView points, PointsView centroids,
                std::int32_t* idx, std::int32_t* count);

inline constexpr double kBallQueryUnitsPerMetre = 16000.0;
inline constexpr std::int32_t kBallQueryMaxDelta = 26000;

struct FixedPointsView {
  const std::int32_t* x = nullptr;
  const std::int32_t* y = nullptr;
  const std::int32_t* z = nullptr;
  std::int64_t n = 0;
};

struct BallQueryFixedParams {
  std::int32_t radius = 640;  // units of 1/16 mm: 0.04 m
  int nsample = 32;
  BallQueryPadding padding = BallQueryPadding::kRepeatFirst;
};

// Metres → ball-query units, rounded to nearest and saturated to ±2^30; NaN → 2^30 (far
// from everything, so never within a radius).
std::int32_t to_ball_query_units(float metres);

void ball_query_fixed_ref(const BallQueryFixedParams& p, FixedPointsView points,
                          FixedPointsView centroids, std::int32_t* idx, std::int32_t* count);
void ball_query_fixed(const BallQueryFixedParams& p, FixedPointsView points,
                      FixedPointsView centroids, std::int32_t* idx, std::int32_t* count);

}  // namespace gendp::kernels
