#include "kernels/radius_exclusion.h"

#include <algorithm>
#include <cmath>

namespace gendp::kernels {
namespace {

inline bool finite3(float x, float y, float z) {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
}

inline bool within(float px, float py, float pz, float qx, float qy, float qz, float r2) {
  const float dx = px - qx, dy = py - qy, dz = pz - qz;
  return dx * dx + dy * dy + dz * dz < r2;
}

std::uint32_t table_size(std::int64_t m) {
  std::uint32_t b = 64;
  while (b < 2 * m) b *= 2;
  return b;
}

// Cell coordinate, clamped so the cast is defined; clamping is monotonic, so two points
// whose cells differ by at most 1 before clamping still do after.
inline std::int32_t cell_of(float x, float inv_cell) {
  const float c = std::floor(x * inv_cell);
  return static_cast<std::int32_t>(std::min(std::max(c, -1048576.0f), 1048576.0f));
}

inline std::uint32_t hash_cell(std::int32_t ix, std::int32_t iy, std::int32_t iz,
                               std::uint32_t mask) {
  const std::uint32_t h = static_cast<std::uint32_t>(ix) * 73856093u ^
                          static_cast<std::uint32_t>(iy) * 19349663u ^
                          static_cast<std::uint32_t>(iz) * 83492791u;
  return (h ^ (h >> 15)) & mask;
}

}  // namespace

std::size_t radius_exclusion_scratch_bytes(std::int64_t m) {
  const std::size_t b = table_size(m);
  // offsets (b + 1), per-point bucket (m), sorted xyz (3 m).
  return (b + 1 + static_cast<std::size_t>(m)) * sizeof(std::uint32_t) +
         3 * static_cast<std::size_t>(m) * sizeof(float) + 64;
}

std::int64_t radius_exclusion_ref(PointsView cand, PointsView cloud, float r, std::uint8_t* keep) {
  const bool active = r > 0.0f && std::isfinite(r);
  const float r2 = r * r;
  std::int64_t kept = 0;
  for (std::int64_t i = 0; i < cand.n; ++i) {
    bool near = false;
    for (std::int64_t j = 0; active && !near && j < cloud.n; ++j) {
      if (!finite3(cloud.x[j], cloud.y[j], cloud.z[j])) continue;
      near = within(cand.x[i], cand.y[i], cand.z[i], cloud.x[j], cloud.y[j], cloud.z[j], r2);
    }
    keep[i] = near ? 0 : 1;
    kept += near ? 0 : 1;
  }
  return kept;
}

std::int64_t radius_exclusion(PointsView cand, PointsView cloud, float r, std::uint8_t* keep,
                              void* scratch) {
  if (!(r > 0.0f) || !std::isfinite(r) || cloud.n <= 0) {
    std::fill(keep, keep + cand.n, std::uint8_t{1});
    return cand.n;
  }
  const std::uint32_t nb = table_size(cloud.n), mask = nb - 1;
  auto* offsets = static_cast<std::uint32_t*>(scratch);
  std::uint32_t* bucket = offsets + nb + 1;
  float* sx = reinterpret_cast<float*>(bucket + cloud.n);
  float* sy = sx + cloud.n;
  float* sz = sy + cloud.n;
  const float inv_cell = 1.0f / (2.0f * r);
  const float r2 = r * r;
  std::fill(offsets, offsets + nb + 1, 0u);
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::int64_t j = 0; j < cloud.n; ++j) {
    const float q[3] = {cloud.x[j], cloud.y[j], cloud.z[j]};
    if (!finite3(q[0], q[1], q[2])) {
      bucket[j] = UINT32_MAX;
      continue;
    }
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], q[a]);
      hi[a] = std::max(hi[a], q[a]);
    }
    bucket[j] =
        hash_cell(cell_of(q[0], inv_cell), cell_of(q[1], inv_cell), cell_of(q[2], inv_cell), mask);
    ++offsets[bucket[j] + 1];
  }
  for (std::uint32_t b = 0; b < nb; ++b) offsets[b + 1] += offsets[b];
  // Scatter with a running cursor per bucket (offsets[b] advances to offsets[b + 1], then is
  // restored by the shift below).
  for (std::int64_t j = 0; j < cloud.n; ++j) {
    if (bucket[j] == UINT32_MAX) continue;
    const std::uint32_t pos = offsets[bucket[j]]++;
    sx[pos] = cloud.x[j];
    sy[pos] = cloud.y[j];
    sz[pos] = cloud.z[j];
  }
  for (std::uint32_t b = nb; b > 0; --b) offsets[b] = offsets[b - 1];
  offsets[0] = 0;
  std::int64_t kept = 0;
  for (std::int64_t i = 0; i < cand.n; ++i) {
    const float p[3] = {cand.x[i], cand.y[i], cand.z[i]};
    bool near = false;
    // Bounding-box reject with a margin of 2r (any point within r is well inside it).
    const bool maybe = finite3(p[0], p[1], p[2]) && p[0] > lo[0] - 2 * r && p[0] < hi[0] + 2 * r &&
                       p[1] > lo[1] - 2 * r && p[1] < hi[1] + 2 * r && p[2] > lo[2] - 2 * r &&
                       p[2] < hi[2] + 2 * r;
    if (maybe) {
      // The float test implies |p - q| < r (1 + 2^-23); a 0.1 % margin covers that and the
      // rounding of p +- 1.001 r, and cell_of is monotonic, so every q that can pass lies in
      // cells [c0, c1] (2 per axis, rarely 3).
      std::int32_t c0[3], c1[3];
      for (int a = 0; a < 3; ++a) {
        c0[a] = cell_of(p[a] - 1.001f * r, inv_cell);
        c1[a] = cell_of(p[a] + 1.001f * r, inv_cell);
      }
      for (std::int32_t iz = c0[2]; !near && iz <= c1[2]; ++iz) {
        for (std::int32_t iy = c0[1]; !near && iy <= c1[1]; ++iy) {
          for (std::int32_t ix = c0[0]; !near && ix <= c1[0]; ++ix) {
            const std::uint32_t b = hash_cell(ix, iy, iz, mask);
            for (std::uint32_t k = offsets[b]; k < offsets[b + 1]; ++k) {
              if (within(p[0], p[1], p[2], sx[k], sy[k], sz[k], r2)) {
                near = true;
                break;
              }
            }
          }
        }
      }
    }
    keep[i] = near ? 0 : 1;
    kept += near ? 0 : 1;
  }
  return kept;
}

}  // namespace gendp::kernels
