#pragma once
// Farthest point sampling with a deterministic start at index 0 (spec §1.7; PointNet++'s
// furthest_point_sample without a random start).
//
//   out[0] = 0; every next pick is the point whose squared distance to the picked set is
//   largest, ties going to the lowest index.
// Edge cases (documented results, both paths):
//   n = 0 or k <= 0       -> returns 0, writes nothing;
//   k > n                 -> after every distinct point is picked the remaining slots
//                            repeat index 0 (all distances are 0 then);
//   non-finite points     -> never picked (except index 0, which is always first); if no
//                            point is finite every slot is 0.
// Returns the number of indices written (k, or 0 as above).
//
// fps_ref is the O(n·k) reference. fps groups the points into spatial buckets with tight
// bounding boxes and skips a bucket whenever the distance from the newest pick to its box
// cannot lower any of its points' distances; the rest is SIMD. It returns exactly the same
// indices (float rounding is monotonic, so the skip test is exact, not approximate).
#include <cstddef>
#include <cstdint>

#include "kernels/geometry.h"

namespace gendp::kernels {

// Scratch for fps_ref: n floats.
std::int64_t fps_ref(PointsView in, std::int64_t k, std::int32_t* out, float* dist);

// Scratch for fps, in bytes (64-byte aligned memory); n must be < 2^24.
std::size_t fps_scratch_bytes(std::int64_t n);
std::int64_t fps(PointsView in, std::int64_t k, std::int32_t* out, void* scratch);

}  // namespace gendp::kernels
