#pragma once
// Bicubic resize with PyTorch `F.interpolate(mode="bicubic", align_corners=False,
// antialias=False)` semantics, for channels-last images: src (in_h × in_w × C) ->
// dst (out_h × out_w × C), row-major, channel fastest. DINOv2 uses it to interpolate its
// 37 × 37 position embedding (C = D channels) to the actual patch grid.
//
//   source coordinate   s = scale · (i + 0.5) - 0.5          (not clamped: cubic)
//   i0 = floor(s), t = s - i0; taps i0-1 .. i0+2, each index clamped to [0, in - 1]
//   weights (Keys, A = -0.75, PyTorch's value):
//     w0 = c2(t + 1), w1 = c1(t), w2 = c1(1 - t), w3 = c2(2 - t)
//     c1(x) = ((A + 2)x - (A + 3))x² + 1          for |x| <= 1
//     c2(x) = ((Ax - 5A)x + 8A)x - 4A              for 1 < |x| < 2
//   the 4 × 4 taps are combined along x first, then along y (as PyTorch does).
//
// `scale_h` / `scale_w` are the source step per output pixel: in / out when the caller
// asks torch for an explicit `size=` (what Hugging Face's Dinov2 does), or 1 / scale_factor
// when it passes `scale_factor=` with recompute_scale_factor=False (the original DINOv2
// code's (h + 0.1) / 37 offset). bicubic_scale() gives in / out.
//
// Both paths compute the weights in float as PyTorch's CPU kernel does for float input;
// bicubic_resize_ref sums the 16 taps per channel in double, bicubic_resize sums in float
// with the same weights (separable, vectorisable over the channels), so they agree to
// float rounding. Used at init only; nothing here allocates. Returns false, touching
// nothing, for an empty size, a null pointer, or a non-positive / non-finite scale.
#include <cstddef>

namespace gendp::kernels {

inline constexpr float kBicubicA = -0.75f;  // PyTorch's upsample_bicubic2d coefficient

inline float bicubic_scale(std::size_t in, std::size_t out) {
  return static_cast<float>(in) / static_cast<float>(out);
}

// The four tap weights for fractional offset t in [0, 1).
void bicubic_weights(float t, float a, float w[4]);

bool bicubic_resize_ref(std::size_t channels, std::size_t in_h, std::size_t in_w, const float* src,
                        std::size_t out_h, std::size_t out_w, float scale_h, float scale_w,
                        float* dst);
bool bicubic_resize(std::size_t channels, std::size_t in_h, std::size_t in_w, const float* src,
                    std::size_t out_h, std::size_t out_w, float scale_h, float scale_w, float* dst);

}  // namespace gendp::kernels
