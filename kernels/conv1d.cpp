#include "kernels/conv1d.h"
#include "kernels/scratch_align.h"

#include <algorithm>
#include <cstdint>

#include "kernels/gemm.h"

namespace gendp::kernels {
namespace {

constexpr std::size_t kAlignFloats = kScratchAlignFloats;

bool shape_valid(const Conv1dShape& s) {
  return s.kernel != 0 && s.stride != 0;
}

// The (Cin·K) reduction length and the im2col layout chosen for the shape.
struct Im2col {
  std::size_t rows;    // Cin·K
  bool transposed;     // Lout × rows (dot path) instead of rows × Lout
  bool direct;         // 1×1, stride 1, no padding, long L: x is the GEMM's B as is
  std::size_t ld;      // leading dimension of the column buffer
  std::size_t floats;  // column buffer size
};

Im2col im2col_plan(const Conv1dShape& s, std::size_t lout) {
  Im2col p{};
  p.rows = s.in_channels * s.kernel;
  p.transposed = lout <= kGemmDotMaxSmallDim;
  p.direct = !p.transposed && s.kernel == 1 && s.stride == 1 && s.padding == 0;
  p.ld = p.transposed ? round_up(p.rows, kAlignFloats) : lout;
  p.floats = p.direct ? 0 : (p.transposed ? lout * p.ld : p.rows * lout);
  return p;
}

// Input sample feeding output o through tap k, or -1 when it falls in the padding.
inline std::ptrdiff_t source_index(const Conv1dShape& s, std::size_t o, std::size_t k) {
  const std::ptrdiff_t l =
      static_cast<std::ptrdiff_t>(o * s.stride + k) - static_cast<std::ptrdiff_t>(s.padding);
  return (l >= 0 && l < static_cast<std::ptrdiff_t>(s.length)) ? l : -1;
}

void build_columns(const Conv1dShape& s, std::size_t lout, const Im2col& p, const float* x,
                   float* cols) {
  if (p.transposed) {
    // cols[o][ci*K + k] = x[ci][o*stride + k - pad]; pad columns of each row zeroed.
    for (std::size_t o = 0; o < lout; ++o) {
      float* row = cols + o * p.ld;
      for (std::size_t ci = 0; ci < s.in_channels; ++ci) {
        const float* xc = x + ci * s.length;
        float* r = row + ci * s.kernel;
        for (std::size_t k = 0; k < s.kernel; ++k) {
          const std::ptrdiff_t l = source_index(s, o, k);
          r[k] = l >= 0 ? xc[l] : 0.0f;
        }
      }
      std::fill(row + p.rows, row + p.ld, 0.0f);
    }
  } else {
    // cols[ci*K + k][o] = x[ci][o*stride + k - pad].
    for (std::size_t ci = 0; ci < s.in_channels; ++ci) {
      const float* xc = x + ci * s.length;
      for (std::size_t k = 0; k < s.kernel; ++k) {
        float* r = cols + (ci * s.kernel + k) * lout;
        for (std::size_t o = 0; o < lout; ++o) {
          const std::ptrdiff_t l = source_index(s, o, k);
          r[o] = l >= 0 ? xc[l] : 0.0f;
        }
      }
    }
  }
}

// The GEMM y (Cout × Lout) = W (Cout × Cin·K) · columns; b and c are filled in by the caller.
GemmArgs gemm_args(const Conv1dShape& s, std::size_t lout, const Im2col& p) {
  GemmArgs g;
  g.m = s.out_channels;
  g.n = lout;
  g.k = p.rows;
  g.lda = p.rows;
  g.ldb = p.direct ? s.length : p.ld;
  g.trans_b = p.transposed;
  g.ldc = lout;
  return g;
}

}  // namespace

Conv1dShape conv1d_same_shape(std::size_t in_channels, std::size_t out_channels, std::size_t length,
                              std::size_t kernel) {
  return {in_channels, out_channels, length, kernel, 1, kernel / 2};
}
Conv1dShape conv1d_downsample_shape(std::size_t channels, std::size_t length) {
  return {channels, channels, length, 3, 2, 1};
}
Conv1dShape conv1x1_shape(std::size_t in_channels, std::size_t out_channels, std::size_t length) {
  return {in_channels, out_channels, length, 1, 1, 0};
}

std::size_t conv1d_out_length(const Conv1dShape& s) {
  if (!shape_valid(s) || s.length == 0) return 0;
  const std::size_t padded = s.length + 2 * s.padding;
  if (padded < s.kernel) return 0;
  return (padded - s.kernel) / s.stride + 1;
}

bool conv1d_ref(const Conv1dShape& s, const float* x, const float* w, const float* bias, float* y) {
  if (!shape_valid(s)) return false;
  const std::size_t lout = conv1d_out_length(s);
  for (std::size_t co = 0; co < s.out_channels; ++co) {
    for (std::size_t o = 0; o < lout; ++o) {
      float acc = 0.0f;
      for (std::size_t ci = 0; ci < s.in_channels; ++ci) {
        for (std::size_t k = 0; k < s.kernel; ++k) {
          const std::ptrdiff_t l = source_index(s, o, k);
          if (l >= 0) acc += w[(co * s.in_channels + ci) * s.kernel + k] * x[ci * s.length + l];
        }
      }
      y[co * lout + o] = bias ? acc + bias[co] : acc;
    }
  }
  return true;
}

std::size_t conv1d_scratch_floats(const Conv1dShape& s) {
  const std::size_t lout = conv1d_out_length(s);
  if (lout == 0 || s.out_channels == 0) return 0;
  const Im2col p = im2col_plan(s, lout);
  return round_up(p.floats, kAlignFloats) + kAlignFloats +
         gemm_scratch_floats(gemm_args(s, lout, p));
}

bool conv1d(const Conv1dShape& s, const float* x, const float* w, const float* bias, float* y,
            std::span<float> scratch) {
  if (!shape_valid(s)) return false;
  const std::size_t lout = conv1d_out_length(s);
  if (lout == 0 || s.out_channels == 0) return true;
  if (scratch.size() < conv1d_scratch_floats(s)) return false;
  const Im2col p = im2col_plan(s, lout);

  float* cols = align_up(scratch.data());
  const std::size_t cols_span = round_up(p.floats, kAlignFloats);
  const std::span<float> gemm_scratch(cols + cols_span,
                                      scratch.data() + scratch.size() - (cols + cols_span));
  if (!p.direct) build_columns(s, lout, p, x, cols);

  if (bias) {
    for (std::size_t co = 0; co < s.out_channels; ++co) {
      std::fill(y + co * lout, y + (co + 1) * lout, bias[co]);
    }
  }
  GemmArgs g = gemm_args(s, lout, p);
  g.a = w;
  g.b = p.direct ? x : cols;
  g.c = y;
  g.beta = bias ? 1.0f : 0.0f;
  return gemm(g, gemm_scratch);
}

}  // namespace gendp::kernels
