#pragma once
// 1-D convolution (PyTorch Conv1d, groups = 1, dilation = 1) for one batch item.
//
//   x     (Cin, L)        channel-major, x[ci*L + l]
//   w     (Cout, Cin, K)  w[(co*Cin + ci)*K + k]
//   bias  (Cout) or nullptr (no bias)
//   y     (Cout, Lout)    y[co*Lout + o] = bias[co] + Σ_ci Σ_k w[co,ci,k] · x[ci, o*stride + k -
//   pad]
//         with x = 0 outside [0, L) (zero padding), Lout = (L + 2·pad - K) / stride + 1.
//
// The runtime's layers are shape helpers over the one general kernel:
//   conv1d_same_shape        K odd, pad K/2, stride 1: Lout = L (Diffusion Policy Conv1dBlock;
//                            an even K gives PyTorch's padding=K//2 result, Lout = L + 1)
//   conv1d_downsample_shape  K 3, stride 2, pad 1: Lout = ceil(L/2) (Downsample1d)
//   conv1x1_shape            K 1, stride 1, pad 0: Lout = L (residual 1×1 conv)
//
// Edge cases (conv1d_ref and conv1d):
//   * kernel == 0 or stride == 0: invalid, returns false, touches nothing.
//   * Cout == 0, or Lout == 0 (L == 0, or L + 2·pad < K): no-op, returns true.
//   * Cin == 0: y = bias (0 without bias).
//   * pad may exceed K (PyTorch allows it): the extra outputs see only padding, y = bias.
//   * y must not overlap x, w or bias.
// conv1d also returns false, touching nothing, if scratch.size() < conv1d_scratch_floats().
//
// Optimised path: im2col into scratch, then gemm() (kernels/gemm.h). For Lout <=
// kGemmDotMaxSmallDim the columns are built transposed (Lout × Cin·K, rows padded to 16
// floats) so the GEMM runs its dot path with the weights read in place; otherwise they are
// built as (Cin·K × Lout) for the packed path. A 1×1 stride-1 conv with a long L feeds x to
// the GEMM directly. Results match conv1d_ref to the GEMM's rounding (see gemm.h).
#include <cstddef>
#include <span>

namespace gendp::kernels {

struct Conv1dShape {
  std::size_t in_channels = 0;
  std::size_t out_channels = 0;
  std::size_t length = 0;  // input length L
  std::size_t kernel = 1;
  std::size_t stride = 1;
  std::size_t padding = 0;
};

Conv1dShape conv1d_same_shape(std::size_t in_channels, std::size_t out_channels, std::size_t length,
                              std::size_t kernel);
Conv1dShape conv1d_downsample_shape(std::size_t channels, std::size_t length);
Conv1dShape conv1x1_shape(std::size_t in_channels, std::size_t out_channels, std::size_t length);

// Lout, or 0 when the shape is invalid or produces no output.
std::size_t conv1d_out_length(const Conv1dShape& s);

bool conv1d_ref(const Conv1dShape& s, const float* x, const float* w, const float* bias, float* y);

std::size_t conv1d_scratch_floats(const Conv1dShape& s);
bool conv1d(const Conv1dShape& s, const float* x, const float* w, const float* bias, float* y,
            std::span<float> scratch);

}  // namespace gendp::kernels
