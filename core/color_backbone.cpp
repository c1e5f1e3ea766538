#include "core/color_backbone.h"

#include <string>

#include "core/init_error.h"

namespace gendp {

ColorPoolBackbone::ColorPoolBackbone(BackboneShape s) : shape_(s) {
  if (s.image_h <= 0 || s.image_w <= 0 || s.grid_h <= 0 || s.grid_w <= 0 || s.dim <= 0 ||
      s.grid_h > s.image_h || s.grid_w > s.image_w) {
    throw InitError("color-pool backbone: invalid shape image " + std::to_string(s.image_h) + "x" +
                    std::to_string(s.image_w) + ", grid " + std::to_string(s.grid_h) + "x" +
                    std::to_string(s.grid_w) + ", dim " + std::to_string(s.dim));
  }
  mix_.resize(static_cast<std::size_t>(s.dim) * 3);
  for (int k = 0; k < s.dim; ++k) {
    for (int c = 0; c < 3; ++c) {
      const unsigned long long h = (static_cast<unsigned long long>(k) * 3 + c) * 2654435761ull;
      mix_[k * 3 + c] =
          k < 3 ? (k == c ? 1.0f : 0.0f) : static_cast<float>(h % 1000) / 500.0f - 1.0f;
    }
  }
}

StepStatus ColorPoolBackbone::compute(const BackboneInput& in, FeatureGridSpan out) {
  const BackboneShape& s = shape_;
  if (!in.color.rgb || in.color.height != s.image_h || in.color.width != s.image_w) {
    return {StepCode::kBadInput, "color-pool backbone: image size differs from its shape"};
  }
  if (!out.data || out.h != s.grid_h || out.w != s.grid_w || out.dim != s.dim) {
    return {StepCode::kBadInput, "color-pool backbone: output grid size differs from its shape"};
  }
  for (int r = 0; r < s.grid_h; ++r) {
    const int y0 = r * s.image_h / s.grid_h, y1 = (r + 1) * s.image_h / s.grid_h;
    for (int c = 0; c < s.grid_w; ++c) {
      const int x0 = c * s.image_w / s.grid_w, x1 = (c + 1) * s.image_w / s.grid_w;
      double sum[3] = {0, 0, 0};
      for (int y = y0; y < y1; ++y) {
        const std::uint8_t* px = in.color.rgb + (static_cast<std::size_t>(y) * s.image_w + x0) * 3;
        for (int x = x0; x < x1; ++x, px += 3) {
          sum[0] += px[0];
          sum[1] += px[1];
          sum[2] += px[2];
        }
      }
      const double n = 255.0 * (y1 - y0) * (x1 - x0);
      const float m[3] = {static_cast<float>(sum[0] / n - 0.5),
                          static_cast<float>(sum[1] / n - 0.5),
                          static_cast<float>(sum[2] / n - 0.5)};
      float* f = out.data + (static_cast<std::size_t>(r) * s.grid_w + c) * s.dim;
      for (int k = 0; k < s.dim; ++k) {
        f[k] = mix_[k * 3] * m[0] + mix_[k * 3 + 1] * m[1] + mix_[k * 3 + 2] * m[2];
      }
    }
  }
  return StepStatus::success();
}

}  // namespace gendp
