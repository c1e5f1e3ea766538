#pragma once
// 1-D convolution (the conv1d.h contract) with output-channel-packed weights, for short
// outputs such as the U-Net's horizon-16 convs (Lout 4..16). conv1d's im2col + GEMM dot path
// reads the (Cout × Cin·K) weights along the reduction, so each weight vector feeds at most
// Lout products and every output ends in a horizontal sum; the U-Net's weights (~15 MB at the
// cpu preset) are streamed once per denoising step that way. Here the weights are repacked
// once (at model load) into panels of kConv1dPanel output channels,
//   packed[(panel·Cin·K + ci·K + k)·P + lane] = w[((panel·P + lane)·Cin + ci)·K + k]
// (lanes past Cout are 0), and each im2col value is broadcast against whole panels: one
// contiguous weight stream per panel, no horizontal sums, no per-call packing.
//
//   conv1d_packed_weight_floats(s)  floats of the packed weights: panels·Cin·K·P
//   conv1d_pack_weights(s, w, out)  w (Cout, Cin, K) -> out
//   conv1d_packed(s, x, packed, bias, y, scratch, panel_begin, panel_end)
//       y (Cout, Lout) for the output channels of panels [panel_begin, panel_end) only
//       (clamped to conv1d_packed_panels(s); the default is all of them); y, x and bias are
//       the whole tensors as in conv1d.h. Each output is Σ over ci·K + k in that order with
//       fused multiply-adds, then + bias: its value does not depend on the panel range or on
//       Cout, so splitting the panels over threads gives bit-identical results.
// Edge cases as conv1d: kernel or stride 0 -> false; Cout == 0 or Lout == 0 -> true (no-op);
// Cin == 0 -> y = bias (0 without); false, touching nothing, when scratch is smaller than
// conv1d_packed_scratch_floats(s). y must not overlap x, the packed weights or bias. Results
// match conv1d_ref to rounding (|Δ| <= ~Cin·K·2^-24·Σ|w·x|), as conv1d does.
#include <cstddef>
#include <span>

#include "kernels/conv1d.h"

namespace gendp::kernels {

// Output channels per packed panel: one SIMD vector.
std::size_t conv1d_packed_panel();
std::size_t conv1d_packed_panels(const Conv1dShape& s);
std::size_t conv1d_packed_weight_floats(const Conv1dShape& s);
void conv1d_pack_weights(const Conv1dShape& s, const float* w, float* packed);

std::size_t conv1d_packed_scratch_floats(const Conv1dShape& s);
bool conv1d_packed(const Conv1dShape& s, const float* x, const float* packed, const float* bias,
                   float* y, std::span<float> scratch, std::size_t panel_begin = 0,
                   std::size_t panel_end = static_cast<std::size_t>(-1));

}  // namespace gendp::kernels
