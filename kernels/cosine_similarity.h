#pragma once
// Semantic channels (spec §1.10): clamped cosine similarity of n feature rows (n x D) with
// S reference descriptors (S x D).
//   out[s * out_stride + i] = clamp(cos(f_i, r_s), 0, 1), NaN -> 0,
//   cos(f, r) = f . r / (max(|f|, eps) * max(|r|, eps)),  eps = 1e-8
// (PyTorch's F.cosine_similarity). A zero feature (a point no view sees) gives 0.
// cosine_similarity_clamped_ref sums in double; cosine_similarity_clamped sums in float
// with SIMD lane accumulators (within 1e-5 of the reference for D <= 4096, tested).
// n = 0 or S = 0 is a no-op; D = 0 gives 0.
#include <cstdint>

namespace gendp::kernels {

inline constexpr float kCosineEps = 1e-8f;

void cosine_similarity_clamped_ref(const float* features, std::int64_t n, int dim,
                                   const float* refs, int num_refs, float* out,
                                   std::int64_t out_stride);
void cosine_similarity_clamped(const float* features, std::int64_t n, int dim, const float* refs,
                               int num_refs, float* out, std::int64_t out_stride);

}  // namespace gendp::kernels
