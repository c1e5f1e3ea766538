#pragma once
// The corner selection of align-corners bilinear sampling (kernels/bilinear_sample.h), shared
// by the sampler and the fused field kernel (kernels/field_fusion.h) so both blend exactly the
// same cells with the same weights, operation for operation.
#include <cmath>
#include <cstdint>

#include "kernels/bilinear_sample.h"

namespace gendp::kernels::bilinear {

// The four corners of one sample: row pointers (null when outside) and weights.
struct Corners {
  const float* f[4] = {nullptr, nullptr, nullptr, nullptr};
  float w[4] = {0, 0, 0, 0};
};

inline float corner_scale(int grid, int image) {
  return image > 1 ? static_cast<float>(grid - 1) / static_cast<float>(image - 1) : 0.0f;
}

inline Corners corners_at(const FeatureGridView& g, float sx, float sy, float u, float v) {
  Corners c;
  const float gx = u * sx, gy = v * sy;
  // Outside [-1, w] no corner can be inside; this also rejects NaN and inf before any cast.
  if (!(gx > -1.0f && gx < static_cast<float>(g.w) && gy > -1.0f && gy < static_cast<float>(g.h))) {
    return c;
  }
  const float fx0 = std::floor(gx), fy0 = std::floor(gy);
  const int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
  const float ax = gx - fx0, ay = gy - fy0;
  const float bx = 1.0f - ax, by = 1.0f - ay;
  const int xs[2] = {x0, x0 + 1}, ys[2] = {y0, y0 + 1};
  const float wx[2] = {bx, ax}, wy[2] = {by, ay};
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 2; ++i) {
      if (xs[i] < 0 || xs[i] >= g.w || ys[j] < 0 || ys[j] >= g.h) continue;
      c.f[j * 2 + i] = g.data + (static_cast<std::int64_t>(ys[j]) * g.w + xs[i]) * g.channels;
      c.w[j * 2 + i] = wx[i] * wy[j];
    }
  }
  return c;
}

}  // namespace gendp::kernels::bilinear
