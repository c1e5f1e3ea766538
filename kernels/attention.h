#pragma once
// Multi-head self-attention of a ViT block (DINOv2 / timm `Attention`, no q/k norm, no
// dropout), for one image: x (T × D) tokens, H heads of size d = D / H.
//
//   qkv  = x · Wqkv^T + bqkv          Wqkv (3D × D) row-major as PyTorch stores it: rows
//                                     [0, D) give q, [D, 2D) k, [2D, 3D) v; within each,
//                                     head h owns the d consecutive rows [h·d, (h+1)·d)
//   q   *= d^-0.5                     (scale applied to q before the product, as DINOv2's
//                                     MemEffAttention/Attention do; the float
//                                     attention_scale(d) below)
//   P_h  = softmax_rows(q_h · k_h^T)  (T × T per head, softmax over the keys)
//   o_h  = P_h · v_h                  (T × d), heads concatenated in order -> o (T × D)
//   y    = o · Wproj^T + bproj        Wproj (D × D)
//
// bqkv (3D) and bproj (D) may each be nullptr (no bias). y must not overlap x, the weights,
// the biases or the scratch.
//
// Shapes and failures (attention_ref and attention alike): T == 0, H == 0, D == 0,
// D % H != 0, or a null x / Wqkv / Wproj / y returns false and touches nothing (y and the
// scratch are not written). Too little scratch (scratch.size() smaller than the matching
// *_scratch_floats) also returns false, touching nothing. There is no "empty" success case:
// an attention over zero tokens is treated as a caller bug.
//
// Edge cases:
//   * T == 1: the single softmax weight is exactly 1 (exp(0) / 1) when the score is finite,
//     so o = v and y = (x·Wv^T + bv)·Wproj^T + bproj.
//   * H == 1: one head of size d = D (scale D^-0.5).
//   * NaN or ±inf anywhere in x: that token's k and v rows are non-finite, and every query
//     attends to every key, so EVERY output row becomes NaN (not only the token's own row).
//     The same holds for non-finite weights feeding k or v; a NaN confined to the q rows of
//     Wqkv poisons the corresponding head of every query (hence every output row).
//   * Large but finite scores are safe: softmax subtracts the row maximum before exp.
//   * The old contents of y and of the scratch are never read (NaN there is harmless).
//
// Scratch:
//   * attention_ref needs attention_ref_scratch_floats(T, D) = 3·T·D (qkv) + T (one score
//     row) + D (one output row before the projection); it works one query row at a time.
//   * attention (optimised) needs attention_scratch_floats(T, D, H): the qkv buffer
//     (3·T·D), one head's score matrix (T·T), the largest GEMM packing need of its four
//     GEMMs (gemm_scratch_floats, see gemm.h: the three A·B^T products take the unpacked
//     dot path, needing none, for T <= kGemmDotMaxSmallDim; P·v is always packed) and
//     64-byte alignment slack. The heads are processed one at a time; each
//     head's output o_h overwrites its own (already consumed) q_h columns in the qkv buffer,
//     so no separate T × D buffer is needed.
//
// The optimised path is built on the repo kernels: linear() for qkv (packed GEMM, or the
// dot path for <= 32 tokens), gemm() for q_h·k_h^T (strided views into qkv, no copies),
// softmax_rows() in place, gemm() for P_h·v_h, and gemm() for the projection reading o with
// leading dimension 3D. Single-threaded, allocation-free, no I/O, no exceptions.
//
// Results: the two paths sum in different orders (and the GEMM uses FMAs; the SIMD exp
// differs from std::exp by ~1 ulp), so they agree to rounding. tests/attention_test.cpp
// propagates the float summation bound γ_n·Σ|a·b| of each stage (qkv, scores, softmax,
// P·v, projection) to a per-output bound and checks against it.
#include <cstddef>
#include <span>

namespace gendp::kernels {

struct AttentionShape {
  std::size_t tokens = 0;  // T
  std::size_t dim = 0;     // D
  std::size_t heads = 0;   // H
};

// True if T > 0, H > 0, D > 0 and D % H == 0.
bool attention_shape_valid(const AttentionShape& s);

// d^-0.5 as a float, computed in double and rounded once (Python's head_dim ** -0.5).
float attention_scale(std::size_t head_dim);

// Floats of scratch attention_ref needs (0 for an invalid shape).
std::size_t attention_ref_scratch_floats(const AttentionShape& s);
// Floats of scratch attention needs (0 for an invalid shape).
std::size_t attention_scratch_floats(const AttentionShape& s);
inline std::size_t attention_scratch_floats(std::size_t tokens, std::size_t dim,
                                            std::size_t heads) {
  return attention_scratch_floats(AttentionShape{tokens, dim, heads});
}

// Plain loops, no FMA contraction, one query row at a time. Returns false on invalid input
// (see above), touching nothing.
bool attention_ref(const AttentionShape& s, const float* x, const float* w_qkv, const float* b_qkv,
                   const float* w_proj, const float* b_proj, float* y, std::span<float> scratch);

// Optimised (GEMM + SIMD softmax). Returns false on invalid input or too little scratch,
// touching nothing.
bool attention(const AttentionShape& s, const float* x, const float* w_qkv, const float* b_qkv,
               const float* w_proj, const float* b_proj, float* y, std::span<float> scratch);

}  // namespace gendp::kernels
