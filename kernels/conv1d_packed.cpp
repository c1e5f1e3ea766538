#include "kernels/conv1d_packed.h"

#include <algorithm>
#include <cstdint>
#include <utility>

#include "kernels/scratch_align.h"
#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

constexpr std::size_t kPanel = kFloatLanes;
// Register blocking: kOb outputs × kV panels of accumulators plus kV weight vectors and the
// broadcast column value must fit the vector registers (32 on AVX-512/AArch64, else 16).
#if defined(__AVX512F__) || defined(__aarch64__)
constexpr std::size_t kOb = 8, kV = 3;
#else
constexpr std::size_t kOb = 4, kV = 2;
#endif

constexpr std::size_t kPrefetchRows = 32;

bool shape_valid(const Conv1dShape& s) {
  return s.kernel != 0 && s.stride != 0;
}

// cols[o·rows + ci·K + k] = x[ci][o·stride + k - pad], 0 in the padding.
void build_columns(const Conv1dShape& s, std::size_t lout, const float* x, float* cols) {
  const std::size_t rows = s.in_channels * s.kernel;
  for (std::size_t o = 0; o < lout; ++o) {
    float* row = cols + o * rows;
    for (std::size_t k = 0; k < s.kernel; ++k) {
      const std::ptrdiff_t l =
          static_cast<std::ptrdiff_t>(o * s.stride + k) - static_cast<std::ptrdiff_t>(s.padding);
      const bool inside = l >= 0 && l < static_cast<std::ptrdiff_t>(s.length);
      for (std::size_t ci = 0; ci < s.in_channels; ++ci) {
        row[ci * s.kernel + k] = inside ? x[ci * s.length + static_cast<std::size_t>(l)] : 0.0f;
      }
    }
  }
}

// tile[o][v·P + lane] = Σ_p cols[o][p] · w[v panel][p][lane] for OB outputs and V panels.
template <std::size_t OB, std::size_t V>
void block(std::size_t rows, const float* cols, const float* w, float* tile) {
  FloatBatch acc[OB][V];
  for (std::size_t o = 0; o < OB; ++o) {
    for (std::size_t v = 0; v < V; ++v) acc[o][v] = FloatBatch(0.0f);
  }
  const std::size_t panel_stride = rows * kPanel;
  for (std::size_t p = 0; p < rows; ++p) {
    FloatBatch wv[V];
    // Each p reads one cache line per panel; the weights come from L3/DRAM (used once per
    // conv), and fetching 32 lines ahead measured ~1.3-2x faster than the hardware prefetch
    // alone on the cpu preset's convs. A prefetch past the end is harmless.
    for (std::size_t v = 0; v < V; ++v) {
      __builtin_prefetch(w + v * panel_stride + (p + kPrefetchRows) * kPanel);
    }
    for (std::size_t v = 0; v < V; ++v) {
      wv[v] = FloatBatch::load_unaligned(w + v * panel_stride + p * kPanel);
    }
    for (std::size_t o = 0; o < OB; ++o) {
      const FloatBatch xb(cols[o * rows + p]);
      for (std::size_t v = 0; v < V; ++v) acc[o][v] = xsimd::fma(wv[v], xb, acc[o][v]);
    }
  }
  for (std::size_t o = 0; o < OB; ++o) {
    for (std::size_t v = 0; v < V; ++v) acc[o][v].store_unaligned(tile + (o * kV + v) * kPanel);
  }
}

using BlockFn = void (*)(std::size_t, const float*, const float*, float*);

template <std::size_t OB, std::size_t... Vs>
constexpr void fill_row(BlockFn* row, std::index_sequence<Vs...>) {
  ((row[Vs] = &block<OB, Vs + 1>), ...);
}
template <std::size_t... Obs>
constexpr auto make_table(std::index_sequence<Obs...>) {
  struct Table {
    BlockFn f[kOb][kV];
  } t{};
  (fill_row<Obs + 1>(t.f[Obs], std::make_index_sequence<kV>{}), ...);
  return t;
}
constexpr auto kBlocks = make_table(std::make_index_sequence<kOb>{});

}  // namespace

std::size_t conv1d_packed_panel() {
  return kPanel;
}

std::size_t conv1d_packed_panels(const Conv1dShape& s) {
  return (s.out_channels + kPanel - 1) / kPanel;
}

std::size_t conv1d_packed_weight_floats(const Conv1dShape& s) {
  return conv1d_packed_panels(s) * s.in_channels * s.kernel * kPanel;
}

void conv1d_pack_weights(const Conv1dShape& s, const float* w, float* packed) {
  const std::size_t rows = s.in_channels * s.kernel;
  for (std::size_t panel = 0; panel < conv1d_packed_panels(s); ++panel) {
    for (std::size_t p = 0; p < rows; ++p) {
      float* dst = packed + (panel * rows + p) * kPanel;
      for (std::size_t lane = 0; lane < kPanel; ++lane) {
        const std::size_t co = panel * kPanel + lane;
        dst[lane] = co < s.out_channels ? w[co * rows + p] : 0.0f;
      }
    }
  }
}

std::size_t conv1d_packed_scratch_floats(const Conv1dShape& s) {
  const std::size_t lout = conv1d_out_length(s);
  if (lout == 0 || s.out_channels == 0) return 0;
  return lout * s.in_channels * s.kernel + kScratchAlignFloats;
}

bool conv1d_packed(const Conv1dShape& s, const float* x, const float* packed, const float* bias,
                   float* y, std::span<float> scratch, std::size_t panel_begin,
                   std::size_t panel_end) {
  if (!shape_valid(s)) return false;
  const std::size_t lout = conv1d_out_length(s);
  if (lout == 0 || s.out_channels == 0) return true;
  if (scratch.size() < conv1d_packed_scratch_floats(s)) return false;
  const std::size_t rows = s.in_channels * s.kernel;
  const std::size_t panels = conv1d_packed_panels(s);
  panel_end = std::min(panel_end, panels);
  if (panel_begin >= panel_end) return true;

  float* cols = align_up(scratch.data());
  build_columns(s, lout, x, cols);
  alignas(64) float tile[kOb * kV * kPanel];
  for (std::size_t p0 = panel_begin; p0 < panel_end; p0 += kV) {
    const std::size_t nv = std::min(kV, panel_end - p0);
    const float* w = packed + p0 * rows * kPanel;
    const std::size_t co0 = p0 * kPanel;
    const std::size_t co1 = std::min(s.out_channels, (p0 + nv) * kPanel);
    for (std::size_t o0 = 0; o0 < lout; o0 += kOb) {
      const std::size_t nob = std::min(kOb, lout - o0);
      if (rows == 0) {
        std::fill(tile, tile + kOb * kV * kPanel, 0.0f);
      } else {
        kBlocks.f[nob - 1][nv - 1](rows, cols + o0 * rows, w, tile);
      }
      // tile rows are kV panels wide whatever nv is: co - co0 indexes within the row.
      for (std::size_t co = co0; co < co1; ++co) {
        float* yr = y + co * lout + o0;
        const float b = bias ? bias[co] : 0.0f;
        for (std::size_t o = 0; o < nob; ++o) {
          const float v = tile[o * kV * kPanel + (co - co0)];
          yr[o] = bias ? v + b : v;
        }
      }
    }
  }
  return true;
}

}  // namespace gendp::kernels
