#pragma once
// Bilinear sampling of a (h, w, C) feature grid at image pixel coordinates, as the field
// evaluation does with PyTorch's grid_sample(align_corners=True, padding_mode='zeros'):
//   the W×H image maps onto the grid with corners aligned:
//     gx = u * (w - 1) / (W - 1),  gy = v * (h - 1) / (H - 1)   (0 when W or H is 1);
//   the four neighbouring grid cells are blended; a cell outside the grid contributes 0.
// Non-finite (u, v) give a zero feature. out is M × C, row per point. M = 0 or C = 0 is a
// no-op. sample_bilinear_ref is the reference; sample_bilinear vectorises over channels
// with the same operation order (bit-identical).
#include <cstdint>

namespace gendp::kernels {

struct FeatureGridView {
  const float* data = nullptr;  // h * w * C, channels last
  int h = 0, w = 0, channels = 0;
};

void sample_bilinear_ref(const FeatureGridView& grid, int image_width, int image_height,
                         const float* u, const float* v, std::int64_t m, float* out);
void sample_bilinear(const FeatureGridView& grid, int image_width, int image_height, const float* u,
                     const float* v, std::int64_t m, float* out);

}  // namespace gendp::kernels
