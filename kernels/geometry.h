#pragma once
// Plain geometry value types shared by the point-cloud kernels. Metres, right-handed.
#include <cstdint>

namespace gendp::kernels {

// Pinhole intrinsics: u = fx * x / z + cx, v = fy * y / z + cy (u = column, v = row, pixel
// centres at integer coordinates).
struct Intrinsics {
  float fx = 1, fy = 1, cx = 0, cy = 0;
};

// Rigid transform p' = R p + t, R row-major.
struct Pose {
  float r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  float t[3] = {0, 0, 0};
};

// Axis-aligned box, bounds inclusive.
struct Box3 {
  float min[3] = {0, 0, 0};
  float max[3] = {0, 0, 0};
};

// Structure-of-arrays view of n points.
struct PointsView {
  const float* x = nullptr;
  const float* y = nullptr;
  const float* z = nullptr;
  std::int64_t n = 0;
};

struct PointsSpan {
  float* x = nullptr;
  float* y = nullptr;
  float* z = nullptr;
  std::int64_t n = 0;
  operator PointsView() const { return {x, y, z, n}; }
};

}  // namespace gendp::kernels
