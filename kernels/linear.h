#pragma once
// Linear layer (PyTorch nn.Linear): y (T × out) = x (T × in) · W^T + b, W stored (out × in)
// row-major as PyTorch keeps it, b (out) or nullptr.
//
// Edge cases (linear_ref and linear):
//   * rows == 0 or out == 0: no-op, returns true.
//   * in == 0: y = b (0 without bias).
//   * y must not overlap x, W or b.
// linear returns false, touching nothing, if scratch.size() < linear_scratch_floats().
//
// The optimised linear is gemm() with B = W^T read through trans_b: up to
// kGemmDotMaxSmallDim rows (the diffusion-step and observation-conditioning MLPs run on one
// row) it takes the GEMM's dot path and reads W in place; more rows (ViT tokens) use the
// packed path. linear_scratch_floats is 0 on the dot path (rows <= 32 and in >= one SIMD
// batch). Results agree with linear_ref to GEMM rounding (see gemm.h).
#include <cstddef>
#include <span>

namespace gendp::kernels {

bool linear_ref(std::size_t rows, std::size_t in, std::size_t out, const float* x, const float* w,
                const float* bias, float* y);

std::size_t linear_scratch_floats(std::size_t rows, std::size_t in, std::size_t out);
bool linear(std::size_t rows, std::size_t in, std::size_t out, const float* x, const float* w,
            const float* bias, float* y, std::span<float> scratch);

}  // namespace gendp::kernels
