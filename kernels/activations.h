#pragma once
// Elementwise activations and row softmax, out of place (y may equal x exactly: in place)
// and in place. Any partial overlap of x and y is not allowed. n == 0 (rows == 0 or
// cols == 0 for softmax) is a no-op. Nothing here allocates.
//
//   relu(x)  = x > 0 ? x : 0                 NaN stays NaN (as torch.relu), -0 -> +0
//   mish(x)  = x · tanh(softplus(x)),        softplus(x) = x > 20 ? x : log1p(exp(x))
//                                            (PyTorch's softplus threshold 20)
//   gelu(x)  = x/2 · (1 + erf(x / √2))       the exact form, PyTorch's default
//   softmax over each row of a (rows × cols) matrix: exp(x - max) / Σ exp(x - max)
//
// Optimised versions (xsimd):
//   * mish uses tanh(log1p(e)) = n / (n + 2) with n = e·(e + 2), e = exp(min(x, 20)); for
//     x > 20 it returns x. Agrees with mish_ref to a few float ulps (relative) for |x| <= 20,
//     exactly above (and see x < -87.3 below).
//   * gelu uses xsimd::erf (a boost.simd rational/polynomial erf, ~1-2 ulp); agrees with
//     gelu_ref to 1e-6 absolute for all finite x (the test measures it).
//   * softmax: max pass, exp pass (xsimd::exp) with the sum, scale pass by 1/sum.
// Tails shorter than one SIMD batch go through a padded batch, so every element of a buffer
// is computed by the same code whatever its index.
//
// Special values: NaN propagates (mish, gelu, relu, and a softmax row holding a NaN becomes
// all NaN); a softmax row whose maximum is +inf, or that is all -inf, becomes NaN (0/0, as in
// PyTorch); gelu(+inf) = mish(+inf) = +inf, while gelu(-inf) and mish(-inf) are NaN (the
// formulas give -inf · 0, and PyTorch returns NaN there too -- checked in the parity test).
// Mish of x < -87.3 is ±0 in the SIMD version (xsimd::exp flushes below FLT_MIN) where the
// reference may return a value below 1.1e-36.
#include <cstddef>

namespace gendp::kernels {

void relu_ref(const float* x, float* y, std::size_t n);
void relu(const float* x, float* y, std::size_t n);
inline void relu_inplace(float* x, std::size_t n) {
  relu(x, x, n);
}

void mish_ref(const float* x, float* y, std::size_t n);
void mish(const float* x, float* y, std::size_t n);
inline void mish_inplace(float* x, std::size_t n) {
  mish(x, x, n);
}

void gelu_ref(const float* x, float* y, std::size_t n);
void gelu(const float* x, float* y, std::size_t n);
inline void gelu_inplace(float* x, std::size_t n) {
  gelu(x, x, n);
}

void softmax_rows_ref(std::size_t rows, std::size_t cols, const float* x, float* y);
void softmax_rows(std::size_t rows, std::size_t cols, const float* x, float* y);
inline void softmax_rows_inplace(std::size_t rows, std::size_t cols, float* x) {
  softmax_rows(rows, cols, x, x);
}

}  // namespace gendp::kernels
