#include "kernels/voxel_grid.h"

#include <algorithm>
#include <cmath>

namespace gendp::kernels {
namespace {

struct KeyMaker {
  float min[3];
  float voxel;
  std::int64_t nx, ny, nz;

  // False when the point is outside the grid or not finite.
  bool key(float x, float y, float z, std::uint32_t* out) const {
    const float gx = std::floor((x - min[0]) / voxel);
    const float gy = std::floor((y - min[1]) / voxel);
    const float gz = std::floor((z - min[2]) / voxel);
    // Range checks in float first: NaN fails them, and no out-of-range cast happens.
    if (!(gx >= 0.0f && gy >= 0.0f && gz >= 0.0f && gx < static_cast<float>(nx) &&
          gy < static_cast<float>(ny) && gz < static_cast<float>(nz))) {
      return false;
    }
    const std::int64_t ix = static_cast<std::int64_t>(gx), iy = static_cast<std::int64_t>(gy);
    const std::int64_t iz = static_cast<std::int64_t>(gz);
    if (ix >= nx || iy >= ny || iz >= nz) return false;  // float rounding at the top edge
    *out = static_cast<std::uint32_t>(ix + nx * (iy + ny * iz));
    return true;
  }
};

KeyMaker key_maker(const VoxelGridParams& p, const VoxelGridDims& d) {
  return {{p.bounds.min[0], p.bounds.min[1], p.bounds.min[2]}, p.voxel_size, d.nx, d.ny, d.nz};
}

// Walks (key, index) pairs sorted by key then index and writes one mean per run of keys.
std::int64_t write_centroids(PointsView in, const std::uint32_t* keys_sorted,
                             const std::uint32_t* idx_sorted, std::int64_t m, PointsSpan out) {
  std::int64_t o = 0;
  std::int64_t i = 0;
  while (i < m) {
    const std::uint32_t k = keys_sorted[i];
    float sx = 0, sy = 0, sz = 0;
    std::int64_t c = 0;
    for (; i < m && keys_sorted[i] == k; ++i, ++c) {
      const std::uint32_t j = idx_sorted[i];
      sx += in.x[j];
      sy += in.y[j];
      sz += in.z[j];
    }
    const float fc = static_cast<float>(c);
    out.x[o] = sx / fc;
    out.y[o] = sy / fc;
    out.z[o] = sz / fc;
    ++o;
  }
  return o;
}

}  // namespace

VoxelGridDims voxel_grid_dims(const VoxelGridParams& p) {
  VoxelGridDims d;
  const float v = p.voxel_size;
  if (!(v > 0.0f) || !std::isfinite(v)) return d;
  double cells = 1;
  std::int64_t n[3];
  for (int a = 0; a < 3; ++a) {
    // The same float arithmetic as the per-point key, so a point on bounds.max is inside.
    const float top = std::floor((p.bounds.max[a] - p.bounds.min[a]) / v);
    if (!(top >= 0.0f) || !(top < 4294967296.0f)) return d;
    n[a] = static_cast<std::int64_t>(top) + 1;
    cells *= static_cast<double>(n[a]);
  }
  if (cells > 4294967296.0) return d;
  d.nx = n[0];
  d.ny = n[1];
  d.nz = n[2];
  d.valid = true;
  return d;
}

std::int64_t voxel_downsample_ref(const VoxelGridParams& p, PointsView in, PointsSpan out,
                                  std::uint32_t* scratch) {
  const VoxelGridDims d = voxel_grid_dims(p);
  if (!d.valid || in.n <= 0) return 0;
  const KeyMaker km = key_maker(p, d);
  std::uint32_t* keys = scratch;        // per compacted point
  std::uint32_t* idx = scratch + in.n;  // compacted point -> input index
  std::uint32_t* order = scratch + 2 * in.n;
  std::int64_t m = 0;
  for (std::int64_t i = 0; i < in.n; ++i) {
    if (km.key(in.x[i], in.y[i], in.z[i], &keys[m])) idx[m++] = static_cast<std::uint32_t>(i);
  }
  for (std::int64_t i = 0; i < m; ++i) order[i] = static_cast<std::uint32_t>(i);
  std::sort(order, order + m, [&](std::uint32_t a, std::uint32_t b) {
    return keys[a] != keys[b] ? keys[a] < keys[b] : a < b;
  });
  // Permute into sorted (key, index) arrays, reusing the last quarter of the scratch.
  std::uint32_t* ks = scratch + 3 * in.n;
  for (std::int64_t i = 0; i < m; ++i) ks[i] = keys[order[i]];
  for (std::int64_t i = 0; i < m; ++i) order[i] = idx[order[i]];
  return write_centroids(in, ks, order, m, out);
}

std::int64_t voxel_downsample(const VoxelGridParams& p, PointsView in, PointsSpan out,
                              std::uint32_t* scratch) {
  const VoxelGridDims d = voxel_grid_dims(p);
  if (!d.valid || in.n <= 0) return 0;
  const KeyMaker km = key_maker(p, d);
  std::uint32_t* keys = scratch;
  std::uint32_t* idx = scratch + in.n;
  std::uint32_t* keys2 = scratch + 2 * in.n;
  std::uint32_t* idx2 = scratch + 3 * in.n;
  std::uint32_t* hist = scratch + 4 * in.n;  // 2048 counters
  std::int64_t m = 0;
  for (std::int64_t i = 0; i < in.n; ++i) {
    if (km.key(in.x[i], in.y[i], in.z[i], &keys[m])) idx[m++] = static_cast<std::uint32_t>(i);
  }
  // LSD radix sort, 11 bits a pass, only as many passes as the largest key needs. Each pass
  // is stable, so equal keys keep input order, as in the reference.
  const std::uint64_t max_key = static_cast<std::uint64_t>(d.nx * d.ny * d.nz - 1);
  for (int shift = 0; shift < 32 && (max_key >> shift) != 0; shift += 11) {
    std::fill(hist, hist + 2048, 0u);
    for (std::int64_t i = 0; i < m; ++i) ++hist[(keys[i] >> shift) & 2047u];
    std::uint32_t sum = 0;
    for (int b = 0; b < 2048; ++b) {
      const std::uint32_t c = hist[b];
      hist[b] = sum;
      sum += c;
    }
    for (std::int64_t i = 0; i < m; ++i) {
      const std::uint32_t pos = hist[(keys[i] >> shift) & 2047u]++;
      keys2[pos] = keys[i];
      idx2[pos] = idx[i];
    }
    std::swap(keys, keys2);
    std::swap(idx, idx2);
  }
  return write_centroids(in, keys, idx, m, out);
}

}  // namespace gendp::kernels
