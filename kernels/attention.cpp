#include "kernels/attention.h"

#include <algorithm>
#include <cmath>

#include "kernels/activations.h"
#include "kernels/gemm.h"
#include "kernels/linear.h"
#include "kernels/scratch_align.h"

namespace gendp::kernels {

bool attention_shape_valid(const AttentionShape& s) {
  return s.tokens > 0 && s.heads > 0 && s.dim > 0 && s.dim % s.heads == 0;
}

float attention_scale(std::size_t head_dim) {
  return static_cast<float>(1.0 / std::sqrt(static_cast<double>(head_dim)));
}

namespace {

bool pointers_valid(const float* x, const float* w_qkv, const float* w_proj, const float* y) {
  return x && w_qkv && w_proj && y;
}

// The GEMMs of the optimised path, pointers left null (filled in by the caller). qkv is the
// T × 3D buffer: q_h at column h·d, k_h at D + h·d, v_h at 2D + h·d, leading dimension 3D.

// scores (T × T) = q_h (T × d, ld 3D) · k_h^T (k_h stored T × d, ld 3D).
GemmArgs scores_args(const AttentionShape& s) {
  GemmArgs g;
  g.m = s.tokens;
  g.n = s.tokens;
  g.k = s.dim / s.heads;
  g.lda = 3 * s.dim;
  g.trans_b = true;
  g.ldb = 3 * s.dim;
  g.ldc = s.tokens;
  return g;
}

// o_h (T × d, written over q_h, ld 3D) = P (T × T) · v_h (T × d, ld 3D).
GemmArgs pv_args(const AttentionShape& s) {
  GemmArgs g;
  g.m = s.tokens;
  g.n = s.dim / s.heads;
  g.k = s.tokens;
  g.lda = s.tokens;
  g.ldb = 3 * s.dim;
  g.ldc = 3 * s.dim;
  return g;
}

// y (T × D) = o (T × D, ld 3D) · Wproj^T (+ beta·y holding the bias rows).
GemmArgs proj_args(const AttentionShape& s) {
  GemmArgs g;
  g.m = s.tokens;
  g.n = s.dim;
  g.k = s.dim;
  g.lda = 3 * s.dim;
  g.trans_b = true;
  g.ldb = s.dim;
  g.ldc = s.dim;
  return g;
}

std::size_t gemm_need(const AttentionShape& s) {
  return std::max({linear_scratch_floats(s.tokens, s.dim, 3 * s.dim),
                   gemm_scratch_floats(scores_args(s)), gemm_scratch_floats(pv_args(s)),
                   gemm_scratch_floats(proj_args(s))});
}

std::size_t qkv_block(const AttentionShape& s) {
  return round_up(3 * s.tokens * s.dim, kScratchAlignFloats);
}
std::size_t scores_block(const AttentionShape& s) {
  return round_up(s.tokens * s.tokens, kScratchAlignFloats);
}

}  // namespace

std::size_t attention_ref_scratch_floats(const AttentionShape& s) {
  if (!attention_shape_valid(s)) return 0;
  return 3 * s.tokens * s.dim + s.tokens + s.dim;
}

std::size_t attention_scratch_floats(const AttentionShape& s) {
  if (!attention_shape_valid(s)) return 0;
  // Leading slack to align the first block; every block is a multiple of 16 floats.
  return kScratchAlignFloats + qkv_block(s) + scores_block(s) + gemm_need(s);
}

bool attention_ref(const AttentionShape& s, const float* x, const float* w_qkv, const float* b_qkv,
                   const float* w_proj, const float* b_proj, float* y, std::span<float> scratch) {
  if (!attention_shape_valid(s) || !pointers_valid(x, w_qkv, w_proj, y)) return false;
  if (scratch.size() < attention_ref_scratch_floats(s)) return false;
  const std::size_t T = s.tokens, D = s.dim, H = s.heads, d = D / H, D3 = 3 * D;
  float* qkv = scratch.data();   // T × 3D
  float* scores = qkv + T * D3;  // T
  float* o = scores + T;         // D
  linear_ref(T, D, D3, x, w_qkv, b_qkv, qkv);
  const float scale = attention_scale(d);
  for (std::size_t t = 0; t < T; ++t) {
    for (std::size_t c = 0; c < D; ++c) qkv[t * D3 + c] *= scale;
  }
  for (std::size_t t = 0; t < T; ++t) {
    for (std::size_t h = 0; h < H; ++h) {
      const float* q = qkv + t * D3 + h * d;
      for (std::size_t j = 0; j < T; ++j) {
        const float* k = qkv + j * D3 + D + h * d;
        float acc = 0.0f;
        for (std::size_t c = 0; c < d; ++c) acc += q[c] * k[c];
        scores[j] = acc;
      }
      softmax_rows_ref(1, T, scores, scores);
      for (std::size_t c = 0; c < d; ++c) {
        float acc = 0.0f;
        for (std::size_t j = 0; j < T; ++j) acc += scores[j] * qkv[j * D3 + 2 * D + h * d + c];
        o[h * d + c] = acc;
      }
    }
    linear_ref(1, D, D, o, w_proj, b_proj, y + t * D);
  }
  return true;
}

bool attention(const AttentionShape& s, const float* x, const float* w_qkv, const float* b_qkv,
               const float* w_proj, const float* b_proj, float* y, std::span<float> scratch) {
  if (!attention_shape_valid(s) || !pointers_valid(x, w_qkv, w_proj, y)) return false;
  if (scratch.size() < attention_scratch_floats(s)) return false;
  const std::size_t T = s.tokens, D = s.dim, H = s.heads, d = D / H, D3 = 3 * D;
  float* qkv = align_up(scratch.data());
  float* scores = qkv + qkv_block(s);
  float* gemm_base = scores + scores_block(s);
  const std::span<float> gemm_scratch(
      gemm_base, scratch.size() - static_cast<std::size_t>(gemm_base - scratch.data()));

  // Every call below is valid by construction (shapes checked, scratch sized from the same
  // arguments), so their results are not re-checked except for defence in depth.
  bool ok = linear(T, D, D3, x, w_qkv, b_qkv, qkv, gemm_scratch);
  const float scale = attention_scale(d);
  for (std::size_t t = 0; t < T; ++t) {
    float* q = qkv + t * D3;
    for (std::size_t c = 0; c < D; ++c) q[c] *= scale;
  }

  for (std::size_t h = 0; h < H; ++h) {
    GemmArgs sc = scores_args(s);
    sc.a = qkv + h * d;
    sc.b = qkv + D + h * d;
    sc.c = scores;
    ok = ok && gemm(sc, gemm_scratch);
    softmax_rows_inplace(T, T, scores);
    // q_h has been consumed: o_h takes its columns.
    GemmArgs pv = pv_args(s);
    pv.a = scores;
    pv.b = qkv + 2 * D + h * d;
    pv.c = qkv + h * d;
    ok = ok && gemm(pv, gemm_scratch);
  }

  if (b_proj) {
    for (std::size_t t = 0; t < T; ++t) std::copy(b_proj, b_proj + D, y + t * D);
  }
  GemmArgs pj = proj_args(s);
  pj.a = qkv;
  pj.b = w_proj;
  pj.c = y;
  pj.beta = b_proj ? 1.0f : 0.0f;
  return ok && gemm(pj, gemm_scratch);
}

}  // namespace gendp::kernels
