#include "kernels/bilinear_sample.h"

#include <cmath>

#include "kernels/bilinear_corners.h"
#include "kernels/simd.h"

namespace gendp::kernels {
using bilinear::corner_scale;
using bilinear::Corners;
using bilinear::corners_at;

void sample_bilinear_ref(const FeatureGridView& g, int image_width, int image_height,
                         const float* u, const float* v, std::int64_t m, float* out) {
  const float sx = corner_scale(g.w, image_width), sy = corner_scale(g.h, image_height);
  const int C = g.channels;
  for (std::int64_t p = 0; p < m; ++p) {
    const Corners c = corners_at(g, sx, sy, u[p], v[p]);
    float* o = out + p * C;
    for (int ch = 0; ch < C; ++ch) {
      float acc = 0.0f;
      for (int k = 0; k < 4; ++k) {
        if (c.f[k]) acc += c.w[k] * c.f[k][ch];
      }
      o[ch] = acc;
    }
  }
}

void sample_bilinear(const FeatureGridView& g, int image_width, int image_height, const float* u,
                     const float* v, std::int64_t m, float* out) {
  using B = FloatBatch;
  constexpr int L = static_cast<int>(kFloatLanes);
  const float sx = corner_scale(g.w, image_width), sy = corner_scale(g.h, image_height);
  const int C = g.channels;
  for (std::int64_t p = 0; p < m; ++p) {
    const Corners c = corners_at(g, sx, sy, u[p], v[p]);
    float* o = out + p * C;
    int ch = 0;
    for (; ch + L <= C; ch += L) {
      B acc(0.0f);
      for (int k = 0; k < 4; ++k) {
        if (c.f[k]) acc = acc + B(c.w[k]) * B::load_unaligned(c.f[k] + ch);
      }
      acc.store_unaligned(o + ch);
    }
    for (; ch < C; ++ch) {
      float acc = 0.0f;
      for (int k = 0; k < 4; ++k) {
        if (c.f[k]) acc += c.w[k] * c.f[k][ch];
      }
      o[ch] = acc;
    }
  }
}

}  // namespace gendp::kernels
