#pragma once
// 1-D transposed convolution (PyTorch ConvTranspose1d, groups = 1, dilation = 1,
// output_padding = 0) for one batch item.
//
//   x     (Cin, L)        channel-major
//   w     (Cin, Cout, K)  w[(ci*Cout + co)*K + k]   (PyTorch's ConvTranspose1d layout)
//   bias  (Cout) or nullptr
//   y     (Cout, Lout)    y[co, l*stride + k - pad] += w[ci,co,k] · x[ci,l] over all ci, l, k
//         whose target lies in [0, Lout); then + bias. Lout = (L - 1)·stride - 2·pad + K.
//
// conv_transpose1d_upsample_shape is Diffusion Policy's Upsample1d, ConvTranspose1d(dim, dim,
// 4, 2, 1): Lout = 2·L.
//
// Edge cases (conv_transpose1d_ref and conv_transpose1d):
//   * kernel == 0 or stride == 0: invalid, returns false, touches nothing.
//   * Cout == 0, L == 0, or (L - 1)·stride + K <= 2·pad (no output): no-op, returns true.
//   * Cin == 0: y = bias (0 without bias).
//   * y must not overlap x, w or bias.
// conv_transpose1d also returns false, touching nothing, if scratch is too small.
//
// Optimised path: cols (Cout·K × L) = W^T · x with gemm() (W read in place as a transposed A),
// then a col2im scatter-add into y. Accumulation order differs from the reference (GEMM
// rounding, see gemm.h, plus up to ceil(K/stride) extra additions per output).
#include <cstddef>
#include <span>

namespace gendp::kernels {

struct ConvTranspose1dShape {
  std::size_t in_channels = 0;
  std::size_t out_channels = 0;
  std::size_t length = 0;  // input length L
  std::size_t kernel = 1;
  std::size_t stride = 1;
  std::size_t padding = 0;
};

ConvTranspose1dShape conv_transpose1d_upsample_shape(std::size_t channels, std::size_t length);

// Lout, or 0 when the shape is invalid or produces no output.
std::size_t conv_transpose1d_out_length(const ConvTranspose1dShape& s);

bool conv_transpose1d_ref(const ConvTranspose1dShape& s, const float* x, const float* w,
                          const float* bias, float* y);

std::size_t conv_transpose1d_scratch_floats(const ConvTranspose1dShape& s);
bool conv_transpose1d(const ConvTranspose1dShape& s, const float* x, const float* w,
                      const float* bias, float* y, std::span<float> scratch);

}  // namespace gendp::kernels
