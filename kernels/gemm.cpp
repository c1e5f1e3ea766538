#include "kernels/gemm.h"
#include "kernels/scratch_align.h"

#include <algorithm>
#include <cstdint>

#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

constexpr std::size_t kLanes = kFloatLanes;
// Architectural vector registers: 32 on AVX-512 and AArch64, 16 on SSE/AVX2.
#if defined(__AVX512F__) || defined(__aarch64__)
constexpr std::size_t kVectorRegisters = 32;
#else
constexpr std::size_t kVectorRegisters = 16;
#endif

// Register blocking: MR rows × NV vectors of accumulators, leaving room for the NV
// B vectors and the broadcast A value. Wide tile for n > one vector, narrow tile otherwise
// (a conv's im2col GEMM has N = L, often 16 or less).
constexpr std::size_t kWideNv = 2;
constexpr std::size_t kWideMr = kVectorRegisters == 32 ? 12 : 6;
constexpr std::size_t kNarrowNv = 1;
constexpr std::size_t kNarrowMr = kVectorRegisters == 32 ? 24 : 12;

// Cache blocking: a KC×NR B micro-panel stays in L1 while MR×KC A micro-panels stream
// from the MC×KC packed A block in L2; the KC×NC packed B panel lives in L2/L3.
constexpr std::size_t kKc = 256;
constexpr std::size_t kMc = 144;
constexpr std::size_t kNc = 1024;
constexpr std::size_t kAlignFloats = kScratchAlignFloats;

struct Tile {
  std::size_t mr, nv;
};
Tile tile_for(std::size_t n) {
  return n <= kLanes ? Tile{kNarrowMr, kNarrowNv} : Tile{kWideMr, kWideNv};
}

std::size_t scratch_for(std::size_t m, std::size_t n, std::size_t k, Tile t) {
  if (m == 0 || n == 0 || k == 0) return 0;
  const std::size_t nr = t.nv * kLanes;
  const std::size_t kc = std::min(k, kKc);
  const std::size_t pack_a = round_up(std::min(m, kMc), t.mr) * kc;
  const std::size_t pack_b = kc * round_up(std::min(n, kNc), nr);
  return pack_a + pack_b + 2 * kAlignFloats;
}

// C(rows×cols) = beta·C with beta possibly 0 (then C is only written).
void scale_c(const GemmArgs& g) {
  for (std::size_t i = 0; i < g.m; ++i) {
    float* c = g.c + i * g.ldc;
    if (g.beta == 0.0f) {
      std::fill(c, c + g.n, 0.0f);
    } else if (g.beta != 1.0f) {
      for (std::size_t j = 0; j < g.n; ++j) c[j] = g.beta * c[j];
    }
  }
}

// Packs rows [i0, i0+mc) × cols [p0, p0+kc) of op(A) into MR-row micro-panels, each
// stored k-major (MR consecutive values per k), zero-padding the last panel's rows.
template <std::size_t MR>
void pack_a(const GemmArgs& g, std::size_t i0, std::size_t mc, std::size_t p0, std::size_t kc,
            float* dst) {
  for (std::size_t ir = 0; ir < mc; ir += MR) {
    const std::size_t rows = std::min(MR, mc - ir);
    if (g.trans_a) {
      for (std::size_t p = 0; p < kc; ++p) {
        const float* src = g.a + (p0 + p) * g.lda + i0 + ir;
        float* d = dst + p * MR;
        std::size_t i = 0;
        for (; i < rows; ++i) d[i] = src[i];
        for (; i < MR; ++i) d[i] = 0.0f;
      }
    } else {
      for (std::size_t i = 0; i < rows; ++i) {
        const float* src = g.a + (i0 + ir + i) * g.lda + p0;
        for (std::size_t p = 0; p < kc; ++p) dst[p * MR + i] = src[p];
      }
      for (std::size_t i = rows; i < MR; ++i) {
        for (std::size_t p = 0; p < kc; ++p) dst[p * MR + i] = 0.0f;
      }
    }
    dst += MR * kc;
  }
}

// Packs rows [p0, p0+kc) × cols [j0, j0+nc) of op(B) into NR-column micro-panels, each
// stored k-major (NR consecutive values per k), zero-padding the last panel's columns.
template <std::size_t NR>
void pack_b(const GemmArgs& g, std::size_t p0, std::size_t kc, std::size_t j0, std::size_t nc,
            float* dst) {
  for (std::size_t jr = 0; jr < nc; jr += NR) {
    const std::size_t cols = std::min(NR, nc - jr);
    if (g.trans_b) {
      for (std::size_t j = 0; j < cols; ++j) {
        const float* src = g.b + (j0 + jr + j) * g.ldb + p0;
        for (std::size_t p = 0; p < kc; ++p) dst[p * NR + j] = src[p];
      }
      for (std::size_t j = cols; j < NR; ++j) {
        for (std::size_t p = 0; p < kc; ++p) dst[p * NR + j] = 0.0f;
      }
    } else if (cols == NR) {
      for (std::size_t p = 0; p < kc; ++p) {
        const float* src = g.b + (p0 + p) * g.ldb + j0 + jr;
        float* d = dst + p * NR;
#pragma GCC unroll 4
        for (std::size_t v = 0; v < NR; v += kLanes) {
          FloatBatch::load_unaligned(src + v).store_aligned(d + v);
        }
      }
    } else {
      for (std::size_t p = 0; p < kc; ++p) {
        const float* src = g.b + (p0 + p) * g.ldb + j0 + jr;
        float* d = dst + p * NR;
        std::size_t j = 0;
        for (; j < cols; ++j) d[j] = src[j];
        for (; j < NR; ++j) d[j] = 0.0f;
      }
    }
    dst += NR * kc;
  }
}

// acc = Σ_p pa[p] ⊗ pb[p] over kc steps, then C(rows×cols) = acc + beta·C (beta == 0: C
// not read). Full tiles go straight to C; partial tiles go through a register-sized buffer.
// A element (i, p) is pa[p * a_cs + i]: a_cs = MR for a packed panel, lda for an unpacked
// panel of a transposed A (whose rows are already contiguous along M).
template <std::size_t MR, std::size_t NV>
void micro_kernel(std::size_t kc, const float* __restrict pa, std::size_t a_cs,
                  const float* __restrict pb, float* c, std::size_t ldc, float beta,
                  std::size_t rows, std::size_t cols) {
  constexpr std::size_t NR = NV * kLanes;
  FloatBatch acc[MR][NV];
#pragma GCC unroll 32
  for (std::size_t i = 0; i < MR; ++i) {
#pragma GCC unroll 4
    for (std::size_t v = 0; v < NV; ++v) acc[i][v] = FloatBatch(0.0f);
  }
  for (std::size_t p = 0; p < kc; ++p) {
    FloatBatch bv[NV];
#pragma GCC unroll 4
    for (std::size_t v = 0; v < NV; ++v) bv[v] = FloatBatch::load_aligned(pb + v * kLanes);
#pragma GCC unroll 32
    for (std::size_t i = 0; i < MR; ++i) {
      const FloatBatch av(pa[i]);
#pragma GCC unroll 4
      for (std::size_t v = 0; v < NV; ++v) acc[i][v] = xsimd::fma(av, bv[v], acc[i][v]);
    }
    pa += a_cs;
    pb += NR;
  }

  if (rows == MR && cols == NR) {
    const FloatBatch vbeta(beta);
#pragma GCC unroll 32
    for (std::size_t i = 0; i < MR; ++i) {
      float* ci = c + i * ldc;
#pragma GCC unroll 4
      for (std::size_t v = 0; v < NV; ++v) {
        FloatBatch r = acc[i][v];
        if (beta == 1.0f) {
          r = r + FloatBatch::load_unaligned(ci + v * kLanes);
        } else if (beta != 0.0f) {
          r = r + vbeta * FloatBatch::load_unaligned(ci + v * kLanes);
        }
        r.store_unaligned(ci + v * kLanes);
      }
    }
    return;
  }
  alignas(64) float tile[MR * NR];
#pragma GCC unroll 32
  for (std::size_t i = 0; i < MR; ++i) {
#pragma GCC unroll 4
    for (std::size_t v = 0; v < NV; ++v) acc[i][v].store_aligned(tile + i * NR + v * kLanes);
  }
  for (std::size_t i = 0; i < rows; ++i) {
    float* ci = c + i * ldc;
    const float* ti = tile + i * NR;
    for (std::size_t j = 0; j < cols; ++j) {
      if (beta == 0.0f) {
        ci[j] = ti[j];
      } else if (beta == 1.0f) {
        ci[j] = ti[j] + ci[j];
      } else {
        ci[j] = ti[j] + beta * ci[j];
      }
    }
  }
}

template <std::size_t MR, std::size_t NV>
void gemm_blocked(const GemmArgs& g, float* scratch) {
  constexpr std::size_t NR = NV * kLanes;
  const std::size_t kc_max = std::min(g.k, kKc);
  float* pa = align_up(scratch);
  float* pb = align_up(pa + round_up(std::min(g.m, kMc), MR) * kc_max);
  for (std::size_t j0 = 0; j0 < g.n; j0 += kNc) {
    const std::size_t nc = std::min(kNc, g.n - j0);
    for (std::size_t p0 = 0; p0 < g.k; p0 += kKc) {
      const std::size_t kc = std::min(kKc, g.k - p0);
      const float beta = p0 == 0 ? g.beta : 1.0f;
      pack_b<NR>(g, p0, kc, j0, nc, pb);
      for (std::size_t i0 = 0; i0 < g.m; i0 += kMc) {
        const std::size_t mc = std::min(kMc, g.m - i0);
        // A panels are reused once per NR column panel; with a single column panel and a
        // transposed A (already contiguous along M) packing would only copy, so full MR
        // panels are read in place and only a ragged last panel is packed.
        const bool direct_a = g.trans_a && nc <= NR;
        if (!direct_a) {
          pack_a<MR>(g, i0, mc, p0, kc, pa);
        } else if (mc % MR != 0) {
          const std::size_t last = mc - mc % MR;
          pack_a<MR>(g, i0 + last, mc - last, p0, kc, pa + last * kc);
        }
        for (std::size_t jr = 0; jr < nc; jr += NR) {
          const std::size_t cols = std::min(NR, nc - jr);
          const float* pbj = pb + jr * kc;
          for (std::size_t ir = 0; ir < mc; ir += MR) {
            const std::size_t rows = std::min(MR, mc - ir);
            float* c = g.c + (i0 + ir) * g.ldc + j0 + jr;
            if (direct_a && rows == MR) {
              const float* a = g.a + p0 * g.lda + i0 + ir;
              micro_kernel<MR, NV>(kc, a, g.lda, pbj, c, g.ldc, beta, rows, cols);
            } else {
              micro_kernel<MR, NV>(kc, pa + ir * kc, MR, pbj, c, g.ldc, beta, rows, cols);
            }
          }
        }
      }
    }
  }
}

// NT dot-product path: C = A · B^T with A (m×k) and B^T's storage (n×k) both contiguous
// along k -- a Linear layer's weight or a conv's transposed im2col. Each TI×TJ tile of C keeps
// TI·TJ vector accumulators along k (no packing, no lane waste when m or n is tiny) and
// reduces them with one transposing horizontal add per kLanes accumulators.
#if defined(__AVX512F__) || defined(__aarch64__)
constexpr std::size_t kDotTi = 4, kDotTj = 4;
#else
constexpr std::size_t kDotTi = 2, kDotTj = 4;
#endif
static_assert((kDotTi * kDotTj) % 8 == 0 && kLanes % 4 == 0, "dot tiles reduce in fours");

// Four accumulators folded into one batch whose 128-bit groups each hold [Σa, Σb, Σc, Σd]
// partial sums. zip_lo/zip_hi interleave within 128-bit groups on every xsimd target
// (SSE/AVX/AVX-512 unpack, NEON zip), so the slot order below holds for all of them.
FloatBatch fold4(const FloatBatch& a, const FloatBatch& b, const FloatBatch& c,
                 const FloatBatch& d) {
  // [a0 c0 a1 c1] + [a2 c2 a3 c3] = [a02 c02 a13 c13] (per 128-bit group), same for b, d.
  const FloatBatch ac = xsimd::zip_lo(a, c) + xsimd::zip_hi(a, c);
  const FloatBatch bd = xsimd::zip_lo(b, d) + xsimd::zip_hi(b, d);
  // [a02 b02 c02 d02] + [a13 b13 c13 d13]
  return xsimd::zip_lo(ac, bd) + xsimd::zip_hi(ac, bd);
}

// sums[j] = horizontal sum of the folded batch's j-th slot over its 128-bit groups.
inline void sum_groups(const FloatBatch& folded, float* sums) {
  alignas(64) float f[kLanes];
  folded.store_aligned(f);
  for (std::size_t j = 0; j < 4; ++j) {
    float s = f[j];
    for (std::size_t g = 4; g < kLanes; g += 4) s += f[g + j];
    sums[j] = s;
  }
}

bool use_dot_path(const GemmArgs& g) {
  return !g.trans_a && g.trans_b && g.k >= kLanes && std::min(g.m, g.n) <= kGemmDotMaxSmallDim;
}

template <std::size_t TI, std::size_t TJ>
void dot_tile(const GemmArgs& g, std::size_t i0, std::size_t j0) {
  // Rows past the edge repeat the last row (in bounds); their sums are discarded.
  const float* a[TI];
  const float* b[TJ];
  for (std::size_t t = 0; t < TI; ++t) a[t] = g.a + std::min(i0 + t, g.m - 1) * g.lda;
  for (std::size_t t = 0; t < TJ; ++t) b[t] = g.b + std::min(j0 + t, g.n - 1) * g.ldb;
  FloatBatch acc[TI * TJ];
#pragma GCC unroll 32
  for (std::size_t t = 0; t < TI * TJ; ++t) acc[t] = FloatBatch(0.0f);
  const std::size_t kv = g.k - g.k % kLanes;
  for (std::size_t p = 0; p < kv; p += kLanes) {
    FloatBatch bv[TJ];
#pragma GCC unroll 8
    for (std::size_t tj = 0; tj < TJ; ++tj) bv[tj] = FloatBatch::load_unaligned(b[tj] + p);
#pragma GCC unroll 8
    for (std::size_t ti = 0; ti < TI; ++ti) {
      const FloatBatch av = FloatBatch::load_unaligned(a[ti] + p);
#pragma GCC unroll 8
      for (std::size_t tj = 0; tj < TJ; ++tj) {
        acc[ti * TJ + tj] = xsimd::fma(av, bv[tj], acc[ti * TJ + tj]);
      }
    }
  }
  alignas(64) float sums[TI * TJ];
#pragma GCC unroll 8
  for (std::size_t t = 0; t < TI * TJ; t += 4) {
    sum_groups(fold4(acc[t], acc[t + 1], acc[t + 2], acc[t + 3]), sums + t);
  }
  for (std::size_t p = kv; p < g.k; ++p) {
    for (std::size_t ti = 0; ti < TI; ++ti) {
      for (std::size_t tj = 0; tj < TJ; ++tj) sums[ti * TJ + tj] += a[ti][p] * b[tj][p];
    }
  }
  const std::size_t ti_end = std::min(TI, g.m - i0), tj_end = std::min(TJ, g.n - j0);
  for (std::size_t ti = 0; ti < ti_end; ++ti) {
    float* c = g.c + (i0 + ti) * g.ldc + j0;
    for (std::size_t tj = 0; tj < tj_end; ++tj) {
      const float s = sums[ti * TJ + tj];
      c[tj] = g.beta == 0.0f ? s : s + g.beta * c[tj];
    }
  }
}

template <std::size_t TI, std::size_t TJ>
void gemm_dot_tiles(const GemmArgs& g) {
  for (std::size_t i0 = 0; i0 < g.m; i0 += TI) {
    for (std::size_t j0 = 0; j0 < g.n; j0 += TJ) dot_tile<TI, TJ>(g, i0, j0);
  }
}

// A single row (a GEMV-like Linear on one token) or a single column would waste 3/4 of a
// square tile on repeated rows, so those get a 1×(TI·TJ) or (TI·TJ)×1 strip instead.
void gemm_dot(const GemmArgs& g) {
  constexpr std::size_t kStrip = kDotTi * kDotTj / 2;
  if (g.m < kDotTi) {
    gemm_dot_tiles<1, kStrip>(g);
  } else if (g.n < kDotTj) {
    gemm_dot_tiles<kStrip, 1>(g);
  } else {
    gemm_dot_tiles<kDotTi, kDotTj>(g);
  }
}

}  // namespace

bool gemm_args_valid(const GemmArgs& g) {
  if (g.m == 0 || g.n == 0) return true;
  if (g.c == nullptr || g.ldc < g.n) return false;
  if (g.k == 0) return true;
  if (g.a == nullptr || g.b == nullptr) return false;
  if (g.lda < (g.trans_a ? g.m : g.k)) return false;
  if (g.ldb < (g.trans_b ? g.k : g.n)) return false;
  return true;
}

bool gemm_ref(const GemmArgs& g) {
  if (!gemm_args_valid(g)) return false;
  for (std::size_t i = 0; i < g.m; ++i) {
    for (std::size_t j = 0; j < g.n; ++j) {
      float s = 0.0f;
      for (std::size_t p = 0; p < g.k; ++p) {
        const float a = g.trans_a ? g.a[p * g.lda + i] : g.a[i * g.lda + p];
        const float b = g.trans_b ? g.b[j * g.ldb + p] : g.b[p * g.ldb + j];
        s += a * b;
      }
      float& c = g.c[i * g.ldc + j];
      c = g.beta == 0.0f ? s : s + g.beta * c;
    }
  }
  return true;
}

std::size_t gemm_scratch_floats(std::size_t m, std::size_t n, std::size_t k) {
  return scratch_for(m, n, k, tile_for(n));
}

std::size_t gemm_scratch_floats(const GemmArgs& g) {
  return use_dot_path(g) ? 0 : gemm_scratch_floats(g.m, g.n, g.k);
}

bool gemm(const GemmArgs& g, std::span<float> scratch) {
  if (!gemm_args_valid(g)) return false;
  if (g.m == 0 || g.n == 0) return true;
  if (scratch.size() < gemm_scratch_floats(g)) return false;
  if (g.k == 0) {
    scale_c(g);
    return true;
  }
  if (use_dot_path(g)) {
    gemm_dot(g);
  } else if (tile_for(g.n).nv == kNarrowNv) {
    gemm_blocked<kNarrowMr, kNarrowNv>(g, scratch.data());
  } else {
    gemm_blocked<kWideMr, kWideNv>(g, scratch.data());
  }
  return true;
}

}  // namespace gendp::kernels
