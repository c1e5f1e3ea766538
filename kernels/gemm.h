#pragma once
// GEMM: C(M×N) = op(A)(M×K) · op(B)(K×N) + beta · C, FP32, row-major with leading dimensions.
//
//   op(A) = A        (stored M×K, element (i,p) at a[i*lda + p], lda >= K)   trans_a = false
//   op(A) = A^T      (stored K×M, element (i,p) at a[p*lda + i], lda >= M)   trans_a = true
//   op(B) = B        (stored K×N, element (p,j) at b[p*ldb + j], ldb >= N)   trans_b = false
//   op(B) = B^T      (stored N×K, element (p,j) at b[j*ldb + p], ldb >= K)   trans_b = true
//   C                (stored M×N, element (i,j) at c[i*ldc + j], ldc >= N)
//
// The optimised gemm() has two paths, both xsimd FMAs, single-threaded:
//   * packed (general): BLIS-style loop nest -- KC×NC panels of op(B) and MC×KC blocks of
//     op(A) packed into caller scratch, an MR×NR register-blocked micro-kernel (AVX-512:
//     12×32, or 24×16 when n <= 16). A transposed A with a single column panel is read in
//     place (packing it would only copy).
//   * dot (A·B^T, !trans_a && trans_b, min(m, n) <= kGemmDotMaxSmallDim, k >= one batch):
//     both operands are contiguous along k, so 4×4 tiles of C accumulate vectors along k with
//     no packing at all -- the shape of a Linear layer on a few tokens and of a conv's
//     transposed im2col, where packing would cost as much as the arithmetic.
// Eigen's GEMM (Map + noalias()) was measured first: it heap-allocates its packing buffers at
// these sizes (2 allocations per 256³ call, above EIGEN_STACK_ALLOCATION_LIMIT) and reached
// ~38 GFLOP/s (~16 % of the measured FMA peak), so it is not used. All packing memory comes
// from the caller's scratch (gemm_scratch_floats()); nothing is allocated.
// Operands whose rows start 64-byte aligned (arena buffers with ld a multiple of 16) run
// markedly faster on the dot path: unaligned rows split every load across cache lines.
//
// Edge cases (both gemm_ref and gemm):
//   * m == 0 or n == 0: no-op, returns true (no pointer is read).
//   * k == 0: C = beta·C (beta == 0: C = 0).
//   * beta == 0: C is write-only -- its old contents (even NaN/Inf) are never read (BLAS
//     semantics). beta == 1 accumulates.
//   * A leading dimension smaller than the stored row length (e.g. lda < K when
//     !trans_a), or a null pointer for a non-empty operand: returns false, touches nothing.
//   * C must not overlap A or B (not checked). Any alignment is accepted.
// gemm additionally returns false, touching nothing, when scratch.size() is smaller than
// gemm_scratch_floats(args) (which is at most gemm_scratch_floats(m, n, k)).
//
// Results: gemm and gemm_ref sum the K products in different orders (and gemm uses fused
// multiply-adds), so they agree to rounding: |Δ| <= ~K·2^-24·Σ_p |a_ip·b_pj|.
#include <cstddef>
#include <span>

namespace gendp::kernels {

struct GemmArgs {
  std::size_t m = 0, n = 0, k = 0;
  const float* a = nullptr;
  std::size_t lda = 0;
  bool trans_a = false;
  const float* b = nullptr;
  std::size_t ldb = 0;
  bool trans_b = false;
  float* c = nullptr;
  std::size_t ldc = 0;
  float beta = 0.0f;
};

// True if the shapes, leading dimensions and pointers are consistent (see above).
bool gemm_args_valid(const GemmArgs& args);

// Plain triple loop (i, j, then p in order), no FMA contraction. Returns gemm_args_valid().
bool gemm_ref(const GemmArgs& args);

// A·B^T with min(m, n) at most this (and k at least one SIMD batch) takes the dot path.
inline constexpr std::size_t kGemmDotMaxSmallDim = 32;

// Scratch (in floats) gemm() needs for these sizes, whatever the transposes: the packed A
// block and B panel plus alignment slack. 0 when m, n or k is 0. Bounded by the blocking
// (K <= 256, M <= 144, N <= 1024 per block): at most ~300 k floats; 256³ needs ~102 k.
std::size_t gemm_scratch_floats(std::size_t m, std::size_t n, std::size_t k);
// The exact need for these arguments: 0 on the dot path, else gemm_scratch_floats(m, n, k).
std::size_t gemm_scratch_floats(const GemmArgs& args);

// Optimised GEMM. Single-threaded, allocation-free. Returns false (touching nothing) on
// invalid args or too little scratch.
bool gemm(const GemmArgs& args, std::span<float> scratch);

}  // namespace gendp::kernels
