#pragma once
// Max over groups (the PointNet++ max-pool over each centroid's neighbours):
//   x (C, G, S) -> out (C, G),  out[c*G + g] = max_s x[(c*G + g)*S + s].
// Equivalently the max of each of the C·G contiguous rows of length S.
//
// Edge cases (group_max_ref and group_max):
//   * C == 0 or G == 0: no-op.
//   * S == 0: every output is -infinity (the identity of max; PyTorch raises instead).
//   * NaN: a row holding a NaN yields NaN (as torch.max / torch.amax); -0 and +0 compare
//     equal, so either may be returned for a row whose maximum is zero.
//   * out must not overlap x.
// The optimised version keeps one xsimd max per batch plus a NaN mask per row, then reduces
// four rows' batches together (interleaving folds); the S % kLanes tail and rows shorter than
// one batch run the scalar loop. Results are identical to the
// reference (max is exact), up to the sign of a zero maximum.
#include <cstddef>

namespace gendp::kernels {

void group_max_ref(std::size_t channels, std::size_t groups, std::size_t samples, const float* x,
                   float* out);
void group_max(std::size_t channels, std::size_t groups, std::size_t samples, const float* x,
               float* out);

}  // namespace gendp::kernels
