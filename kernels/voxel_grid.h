#pragma once
// Voxel-grid downsample: one centroid per occupied voxel, in a deterministic order.
//
// The grid is anchored at bounds.min with cubic cells of voxel_size:
//   cell (ix, iy, iz) = floor((p - bounds.min) / voxel_size), ix in [0, nx) etc.,
//   nx = floor((bounds.max - bounds.min) / voxel_size) + 1.
// Points outside the grid or not finite are dropped. Output points are the per-cell means
// (summed in float in input order, then divided by the count), ordered by the cell key
// ix + nx * (iy + ny * iz) ascending. Returns the number of output points (<= n; 0 for
// n = 0 or an invalid grid: voxel_size <= 0 or not finite, max < min, or more than 2^32
// cells). `out` must hold n points.
//
// voxel_downsample_ref sorts with std::sort (O(n log n)); voxel_downsample uses an LSD
// radix sort of the 32-bit keys (O(n)). Both give bit-identical results.
#include <cstdint>

#include "kernels/geometry.h"

namespace gendp::kernels {

struct VoxelGridParams {
  float voxel_size = 0.002f;
  Box3 bounds;
};

struct VoxelGridDims {
  std::int64_t nx = 0, ny = 0, nz = 0;
  bool valid = false;  // false for the invalid grids listed above
};

VoxelGridDims voxel_grid_dims(const VoxelGridParams& p);

// Scratch for either path, in uint32 elements.
inline std::int64_t voxel_downsample_scratch_u32(std::int64_t n) {
  return 4 * n + 2048;
}

std::int64_t voxel_downsample_ref(const VoxelGridParams& p, PointsView in, PointsSpan out,
                                  std::uint32_t* scratch);
std::int64_t voxel_downsample(const VoxelGridParams& p, PointsView in, PointsSpan out,
                              std::uint32_t* scratch);

}  // namespace gendp::kernels
