#include "kernels/conv_transpose1d.h"
#include "kernels/scratch_align.h"

#include <algorithm>
#include <cstdint>

#include "kernels/gemm.h"

namespace gendp::kernels {
namespace {

constexpr std::size_t kAlignFloats = kScratchAlignFloats;

bool shape_valid(const ConvTranspose1dShape& s) {
  return s.kernel != 0 && s.stride != 0;
}

// Output position fed by input l through tap k, or -1 outside [0, lout).
inline std::ptrdiff_t target_index(const ConvTranspose1dShape& s, std::size_t lout, std::size_t l,
                                   std::size_t k) {
  const std::ptrdiff_t o =
      static_cast<std::ptrdiff_t>(l * s.stride + k) - static_cast<std::ptrdiff_t>(s.padding);
  return (o >= 0 && o < static_cast<std::ptrdiff_t>(lout)) ? o : -1;
}

void fill_bias(const float* bias, std::size_t cout, std::size_t lout, float* y) {
  for (std::size_t co = 0; co < cout; ++co) {
    std::fill(y + co * lout, y + (co + 1) * lout, bias ? bias[co] : 0.0f);
  }
}

}  // namespace

ConvTranspose1dShape conv_transpose1d_upsample_shape(std::size_t channels, std::size_t length) {
  return {channels, channels, length, 4, 2, 1};
}

std::size_t conv_transpose1d_out_length(const ConvTranspose1dShape& s) {
  if (!shape_valid(s) || s.length == 0) return 0;
  const std::size_t full = (s.length - 1) * s.stride + s.kernel;
  return full > 2 * s.padding ? full - 2 * s.padding : 0;
}

bool conv_transpose1d_ref(const ConvTranspose1dShape& s, const float* x, const float* w,
                          const float* bias, float* y) {
  if (!shape_valid(s)) return false;
  const std::size_t lout = conv_transpose1d_out_length(s);
  if (lout == 0 || s.out_channels == 0) return true;
  fill_bias(nullptr, s.out_channels, lout, y);
  for (std::size_t ci = 0; ci < s.in_channels; ++ci) {
    for (std::size_t l = 0; l < s.length; ++l) {
      const float xv = x[ci * s.length + l];
      for (std::size_t co = 0; co < s.out_channels; ++co) {
        const float* wk = w + (ci * s.out_channels + co) * s.kernel;
        for (std::size_t k = 0; k < s.kernel; ++k) {
          const std::ptrdiff_t o = target_index(s, lout, l, k);
          if (o >= 0) y[co * lout + o] += xv * wk[k];
        }
      }
    }
  }
  if (bias) {
    for (std::size_t co = 0; co < s.out_channels; ++co) {
      for (std::size_t o = 0; o < lout; ++o) y[co * lout + o] += bias[co];
    }
  }
  return true;
}

std::size_t conv_transpose1d_scratch_floats(const ConvTranspose1dShape& s) {
  const std::size_t lout = conv_transpose1d_out_length(s);
  if (lout == 0 || s.out_channels == 0) return 0;
  const std::size_t rows = s.out_channels * s.kernel;
  GemmArgs g;  // as in conv_transpose1d: A = W^T (trans_a), B = x
  g.m = rows;
  g.n = s.length;
  g.k = s.in_channels;
  g.lda = rows;
  g.trans_a = true;
  g.ldb = s.length;
  g.ldc = s.length;
  return round_up(rows * s.length, kAlignFloats) + kAlignFloats + gemm_scratch_floats(g);
}

bool conv_transpose1d(const ConvTranspose1dShape& s, const float* x, const float* w,
                      const float* bias, float* y, std::span<float> scratch) {
  if (!shape_valid(s)) return false;
  const std::size_t lout = conv_transpose1d_out_length(s);
  if (lout == 0 || s.out_channels == 0) return true;
  if (scratch.size() < conv_transpose1d_scratch_floats(s)) return false;
  const std::size_t rows = s.out_channels * s.kernel;

  // cols[co*K + k][l] = Σ_ci w[ci][co][k] · x[ci][l]: A = W^T stored (Cin × Cout·K).
  float* cols = align_up(scratch.data());
  float* gemm_begin = cols + round_up(rows * s.length, kAlignFloats);
  const std::span<float> gemm_scratch(gemm_begin, scratch.data() + scratch.size() - gemm_begin);
  GemmArgs g;
  g.m = rows;
  g.n = s.length;
  g.k = s.in_channels;
  g.a = w;
  g.lda = rows;
  g.trans_a = true;
  g.b = x;
  g.ldb = s.length;
  g.c = cols;
  g.ldc = s.length;
  g.beta = 0.0f;
  if (!gemm(g, gemm_scratch)) return false;

  // col2im: y[co][l*stride + k - pad] += cols[co*K + k][l].
  fill_bias(bias, s.out_channels, lout, y);
  for (std::size_t co = 0; co < s.out_channels; ++co) {
    float* yc = y + co * lout;
    for (std::size_t k = 0; k < s.kernel; ++k) {
      const float* ck = cols + (co * s.kernel + k) * s.length;
      // o = l*stride + off must lie in [0, lout): l in [l_begin, l_end).
      const std::ptrdiff_t off =
          static_cast<std::ptrdiff_t>(k) - static_cast<std::ptrdiff_t>(s.padding);
      const auto stride = static_cast<std::ptrdiff_t>(s.stride);
      const std::ptrdiff_t l_begin = off >= 0 ? 0 : (-off + stride - 1) / stride;
      const std::ptrdiff_t room = static_cast<std::ptrdiff_t>(lout) - off;
      const std::ptrdiff_t l_end =
          room <= 0 ? 0
                    : std::min(static_cast<std::ptrdiff_t>(s.length), (room + stride - 1) / stride);
      for (std::ptrdiff_t l = l_begin; l < l_end; ++l) {
        yc[l * stride + off] += ck[l];
      }
    }
  }
  return true;
}

}  // namespace gendp::kernels
