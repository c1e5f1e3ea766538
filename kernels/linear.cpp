#include "kernels/linear.h"

#include <algorithm>

#include "kernels/gemm.h"

namespace gendp::kernels {

bool linear_ref(std::size_t rows, std::size_t in, std::size_t out, const float* x, const float* w,
                const float* bias, float* y) {
  for (std::size_t t = 0; t < rows; ++t) {
    for (std::size_t o = 0; o < out; ++o) {
      float acc = 0.0f;
      for (std::size_t i = 0; i < in; ++i) acc += x[t * in + i] * w[o * in + i];
      y[t * out + o] = bias ? acc + bias[o] : acc;
    }
  }
  return true;
}

namespace {

// y (rows × out) = x (rows × in) · W^T; pointers and beta are filled in by the caller.
GemmArgs gemm_args(std::size_t rows, std::size_t in, std::size_t out) {
  GemmArgs g;
  g.m = rows;
  g.n = out;
  g.k = in;
  g.lda = in;
  g.ldb = in;
  g.trans_b = true;
  g.ldc = out;
  return g;
}

}  // namespace

std::size_t linear_scratch_floats(std::size_t rows, std::size_t in, std::size_t out) {
  return gemm_scratch_floats(gemm_args(rows, in, out));
}

bool linear(std::size_t rows, std::size_t in, std::size_t out, const float* x, const float* w,
            const float* bias, float* y, std::span<float> scratch) {
  if (rows == 0 || out == 0) return true;
  if (scratch.size() < linear_scratch_floats(rows, in, out)) return false;
  if (bias) {
    for (std::size_t t = 0; t < rows; ++t) std::copy(bias, bias + out, y + t * out);
  }
  GemmArgs g = gemm_args(rows, in, out);
  g.a = x;
  g.b = w;
  g.c = y;
  g.beta = bias ? 1.0f : 0.0f;
  return gemm(g, scratch);
}

}  // namespace gendp::kernels
