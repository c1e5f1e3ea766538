#include "kernels/bicubic_resize.h"

#include <cmath>
#include <cstdint>

namespace gendp::kernels {

namespace {

float cubic1(float x, float a) {
  return ((a + 2.0f) * x - (a + 3.0f)) * x * x + 1.0f;
}
float cubic2(float x, float a) {
  return ((a * x - 5.0f * a) * x + 8.0f * a) * x - 4.0f * a;
}

bool args_ok(std::size_t channels, std::size_t in_h, std::size_t in_w, const float* src,
             std::size_t out_h, std::size_t out_w, float scale_h, float scale_w, const float* dst) {
  return channels > 0 && in_h > 0 && in_w > 0 && out_h > 0 && out_w > 0 && src && dst &&
         std::isfinite(scale_h) && std::isfinite(scale_w) && scale_h > 0.0f && scale_w > 0.0f;
}

// One axis: base index (before the -1 offset) and the four weights of output i.
struct Taps {
  std::int64_t idx[4];
  float w[4];
};

Taps taps_for(std::size_t i, std::size_t in, float scale) {
  const float s = scale * (static_cast<float>(i) + 0.5f) - 0.5f;
  const float f = std::floor(s);
  Taps t{};
  bicubic_weights(s - f, kBicubicA, t.w);
  const auto i0 = static_cast<std::int64_t>(f);
  const auto last = static_cast<std::int64_t>(in) - 1;
  for (int k = 0; k < 4; ++k) {
    std::int64_t j = i0 - 1 + k;
    t.idx[k] = j < 0 ? 0 : (j > last ? last : j);
  }
  return t;
}

}  // namespace

void bicubic_weights(float t, float a, float w[4]) {
  w[0] = cubic2(t + 1.0f, a);
  w[1] = cubic1(t, a);
  const float u = 1.0f - t;
  w[2] = cubic1(u, a);
  w[3] = cubic2(u + 1.0f, a);
}

bool bicubic_resize_ref(std::size_t channels, std::size_t in_h, std::size_t in_w, const float* src,
                        std::size_t out_h, std::size_t out_w, float scale_h, float scale_w,
                        float* dst) {
  if (!args_ok(channels, in_h, in_w, src, out_h, out_w, scale_h, scale_w, dst)) return false;
  for (std::size_t oy = 0; oy < out_h; ++oy) {
    const Taps ty = taps_for(oy, in_h, scale_h);
    for (std::size_t ox = 0; ox < out_w; ++ox) {
      const Taps tx = taps_for(ox, in_w, scale_w);
      for (std::size_t c = 0; c < channels; ++c) {
        double acc = 0.0;
        for (int ky = 0; ky < 4; ++ky) {
          double row = 0.0;
          for (int kx = 0; kx < 4; ++kx) {
            const std::size_t at = (static_cast<std::size_t>(ty.idx[ky]) * in_w +
                                    static_cast<std::size_t>(tx.idx[kx])) *
                                       channels +
                                   c;
            row += static_cast<double>(tx.w[kx]) * src[at];
          }
          acc += static_cast<double>(ty.w[ky]) * row;
        }
        dst[(oy * out_w + ox) * channels + c] = static_cast<float>(acc);
      }
    }
  }
  return true;
}

bool bicubic_resize(std::size_t channels, std::size_t in_h, std::size_t in_w, const float* src,
                    std::size_t out_h, std::size_t out_w, float scale_h, float scale_w,
                    float* dst) {
  if (!args_ok(channels, in_h, in_w, src, out_h, out_w, scale_h, scale_w, dst)) return false;
  for (std::size_t oy = 0; oy < out_h; ++oy) {
    const Taps ty = taps_for(oy, in_h, scale_h);
    for (std::size_t ox = 0; ox < out_w; ++ox) {
      const Taps tx = taps_for(ox, in_w, scale_w);
      float* out = dst + (oy * out_w + ox) * channels;
      for (std::size_t c = 0; c < channels; ++c) out[c] = 0.0f;
      for (int ky = 0; ky < 4; ++ky) {
        const float* r = src + static_cast<std::size_t>(ty.idx[ky]) * in_w * channels;
        const float* p0 = r + static_cast<std::size_t>(tx.idx[0]) * channels;
        const float* p1 = r + static_cast<std::size_t>(tx.idx[1]) * channels;
        const float* p2 = r + static_cast<std::size_t>(tx.idx[2]) * channels;
        const float* p3 = r + static_cast<std::size_t>(tx.idx[3]) * channels;
        const float wy = ty.w[ky];
        for (std::size_t c = 0; c < channels; ++c) {
          const float row = tx.w[0] * p0[c] + tx.w[1] * p1[c] + tx.w[2] * p2[c] + tx.w[3] * p3[c];
          out[c] += wy * row;
        }
      }
    }
  }
  return true;
}

}  // namespace gendp::kernels
