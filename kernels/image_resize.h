#pragma once
// Antialiased separable resampling with the semantics PIL's Image.resize and PyTorch's
// `F.interpolate(..., align_corners=False, antialias=True)` share, for channels-last float
// images: src (in_h × in_w × C) -> dst (out_h × out_w × C), channel fastest.
//
// Per axis, with scale = in / out:
//   support  = r · max(scale, 1)         r = 1 (triangle / bilinear), 2 (cubic)
//   center_i = scale · (i + 0.5)
//   taps j in [xmin, xmax): xmin = max(trunc(center - support + 0.5), 0),
//                           xmax = min(trunc(center + support + 0.5), in)
//   weight_j = filter((j - center + 0.5) / max(scale, 1)), normalised to sum 1
// The window is cut at the borders and renormalised (no index clamping). Filters:
//   kTriangle  1 - |x| for |x| < 1               (PIL BILINEAR; torch bilinear + antialias)
//   kCubic     Keys cubic with a = -0.5, |x| < 2  (PIL BICUBIC; torch bicubic + antialias)
// When upsampling (scale <= 1) the triangle filter is plain bilinear interpolation with
// edge clamping, so for DINOv2's 240×320 -> 336×448 image resize this equals torchvision's
// Resize on a tensor and PIL's (before PIL rounds to uint8; see round_to_u8 below).
// Hugging Face's Dinov2WithRegisters interpolates its position embedding with kCubic.
//
// The optimised path precomputes each axis's taps once (resample_axis_plan, at init, into
// caller memory) and runs a horizontal pass into caller scratch, then a vertical pass, in
// float. resample_aa_ref recomputes the weights for every output sample in double and sums
// in double. They agree to float rounding. Nothing here allocates or throws; bad arguments
// return false and touch nothing.
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace gendp::kernels {

enum class ResampleFilter : std::uint8_t { kTriangle, kCubic };

// The most taps any output sample of this axis uses (0 for an empty axis).
std::size_t resample_max_taps(std::size_t in, std::size_t out, ResampleFilter filter);

// Writes start[out], count[out] and weights[out · max_taps] (zero padded). max_taps must be
// at least resample_max_taps(in, out, filter).
bool resample_axis_plan(std::size_t in, std::size_t out, ResampleFilter filter,
                        std::size_t max_taps, std::int32_t* start, std::int32_t* count,
                        float* weights);

struct ResampleAxis {
  std::size_t in = 0, out = 0, max_taps = 0;
  const std::int32_t* start = nullptr;
  const std::int32_t* count = nullptr;
  const float* weights = nullptr;
};

// Scratch resample_aa needs: in_h · out_w · channels floats.
inline std::size_t resample_aa_tmp_floats(std::size_t in_h, std::size_t out_w,
                                          std::size_t channels) {
  return in_h * out_w * channels;
}

// Rows [row_begin, row_end) of the output only (for splitting over threads); the horizontal
// pass covers just the source rows those output rows read. tmp must hold
// resample_aa_tmp_floats(y.in, x.out, channels) and is indexed by source row; calls that run
// concurrently need separate tmp buffers (neighbouring ranges share source rows).
bool resample_aa_rows(const ResampleAxis& y, const ResampleAxis& x, std::size_t channels,
                      const float* src, float* tmp, float* dst, std::size_t row_begin,
                      std::size_t row_end);
inline bool resample_aa(const ResampleAxis& y, const ResampleAxis& x, std::size_t channels,
                        const float* src, float* tmp, float* dst) {
  return resample_aa_rows(y, x, channels, src, tmp, dst, 0, y.out);
}

bool resample_aa_ref(ResampleFilter filter, std::size_t channels, std::size_t in_h,
                     std::size_t in_w, const float* src, std::size_t out_h, std::size_t out_w,
                     float* dst);

// PIL stores its resize result as uint8: v -> clamp(floor(v + 0.5), 0, 255). (PIL sums in
// 22-bit fixed point, so a value within ~1e-6 of a .5 boundary may round the other way.)
// NaN gives 0.
inline float round_to_u8(float v) {
  if (!(v >= 0.0f)) return 0.0f;
  if (v >= 255.0f) return 255.0f;
  return std::floor(v + 0.5f);
}

}  // namespace gendp::kernels
