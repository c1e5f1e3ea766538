#pragma once
// Sinusoidal timestep embedding, as Diffusion Policy's SinusoidalPosEmb:
//   half = dim / 2,  scale = ln(10000) / (half - 1),  freq_i = exp(-scale · i)  (i < half)
//   out[b] = [sin(t_b · freq_0 .. freq_{half-1}),  cos(t_b · freq_0 .. freq_{half-1})]
// for `count` timesteps t (one row of sinusoidal_embedding_width(dim) = 2·half floats each).
// Arithmetic follows PyTorch's float32 evaluation: scale is rounded to float once, the
// exponent (float)i · -scale is a float product, and t · freq is a float product.
//
// Edge cases (both versions):
//   * dim < 2 (half == 0) or count == 0: no-op.
//   * odd dim: rows are dim - 1 wide (PyTorch's output also has 2·(dim//2) columns).
//   * half == 1 (dim 2 or 3): scale would be ln(10000)/0; the single frequency is
//     exp(-scale·0) = 1 here, where PyTorch computes inf·0 = NaN.
//   * out must not overlap t.
// The optimised version computes the frequencies with xsimd::exp and uses xsimd::sincos;
// it matches the reference to ~ulp(t·freq) (see tests/sinusoidal_embedding_test.cpp).
#include <cstddef>

namespace gendp::kernels {

inline constexpr std::size_t sinusoidal_embedding_width(std::size_t dim) {
  return dim / 2 * 2;
}

void sinusoidal_embedding_ref(const float* t, std::size_t count, std::size_t dim, float* out);
void sinusoidal_embedding(const float* t, std::size_t count, std::size_t dim, float* out);

}  // namespace gendp::kernels
