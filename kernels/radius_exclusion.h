#pragma once
// Robot exclusion (spec §1.5): which candidate points lie closer than r to any point of an
// obstacle cloud (the dense robot cloud at the current joint positions).
//   keep[i] = 0 if some finite cloud point q has |p_i - q|^2 < r^2 (float), else 1.
// Non-finite cloud points are ignored; a non-finite candidate is kept (it is never within
// r of anything). r <= 0 or not finite, or an empty cloud, keeps everything. Returns the
// number of kept points.
//
// radius_exclusion_ref compares every pair (O(n m)). radius_exclusion hashes the cloud into
// cubic cells of side 2r (counting sort into caller scratch, O(m)) and checks each
// candidate only against the cells that overlap its [p - r, p + r] box (at most 8), after
// a bounding-box reject. The distance test is the same float expression, so both give
// identical masks (for coordinates below ~10^4 r, e.g. 100 m at r = 1 cm, where the cell
// margin of 0.1 % r exceeds the float spacing).
#include <cstddef>
#include <cstdint>

#include "kernels/geometry.h"

namespace gendp::kernels {

// Scratch for radius_exclusion with a cloud of at most m points, in bytes.
std::size_t radius_exclusion_scratch_bytes(std::int64_t m);

std::int64_t radius_exclusion_ref(PointsView candidates, PointsView cloud, float r,
                                  std::uint8_t* keep);
std::int64_t radius_exclusion(PointsView candidates, PointsView cloud, float r, std::uint8_t* keep,
                              void* scratch);

}  // namespace gendp::kernels
