#include "kernels/farthest_point_sampling.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr std::int64_t kBucketTarget = 192;  // points per bucket, measured sweet spot
constexpr std::int64_t kMaxN = std::int64_t{1} << 24;

inline bool finite3(float x, float y, float z) {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
}

inline float sq_dist(float ax, float ay, float az, float bx, float by, float bz) {
  const float dx = ax - bx, dy = ay - by, dz = az - bz;
  return dx * dx + dy * dy + dz * dz;
}

std::int64_t max_buckets(std::int64_t n) {
  return n / kBucketTarget + 64;
}

// Bump-carves the scratch block.
struct Carver {
  std::byte* p;
  template <class T>
  T* take(std::int64_t count) {
    T* out = reinterpret_cast<T*>(p);
    const std::size_t bytes = static_cast<std::size_t>(count) * sizeof(T);
    p += (bytes + 63) / 64 * 64;
    return out;
  }
};

struct Bucket {
  float lo[3], hi[3];
  float max_dist;
  std::int32_t arg;  // original index of the point with max_dist (lowest on ties)
  std::int32_t begin, end;
};

}  // namespace

std::int64_t fps_ref(PointsView in, std::int64_t k, std::int32_t* out, float* dist) {
  if (in.n <= 0 || k <= 0) return 0;
  for (std::int64_t i = 0; i < in.n; ++i) {
    dist[i] = finite3(in.x[i], in.y[i], in.z[i]) ? kInf : -1.0f;
  }
  std::int64_t last = 0;
  out[0] = 0;
  for (std::int64_t s = 1; s < k; ++s) {
    const float lx = in.x[last], ly = in.y[last], lz = in.z[last];
    float best = -1.0f;
    std::int64_t best_i = 0;
    for (std::int64_t i = 0; i < in.n; ++i) {
      const float d = sq_dist(in.x[i], in.y[i], in.z[i], lx, ly, lz);
      if (d < dist[i]) dist[i] = d;
      if (dist[i] > best) {
        best = dist[i];
        best_i = i;
      }
    }
    out[s] = static_cast<std::int32_t>(best_i);
    last = best_i;
  }
  return k;
}

std::size_t fps_scratch_bytes(std::int64_t n) {
  const std::int64_t nb = max_buckets(n);
  auto a = [](std::size_t b) { return (b + 63) / 64 * 64; };
  return 4 * a(n * sizeof(float)) + a(n * sizeof(std::int32_t)) + a(nb * sizeof(Bucket)) +
         a((nb + 1) * sizeof(std::int32_t));
}

std::int64_t fps(PointsView in, std::int64_t k, std::int32_t* out, void* scratch) {
  using B = FloatBatch;
  constexpr std::int64_t L = static_cast<std::int64_t>(kFloatLanes);
  const std::int64_t n = in.n;
  if (n <= 0 || k <= 0 || n >= kMaxN) return 0;

  Carver c{static_cast<std::byte*>(scratch)};
  float* px = c.take<float>(n);
  float* py = c.take<float>(n);
  float* pz = c.take<float>(n);
  float* dist = c.take<float>(n);
  std::int32_t* orig = c.take<std::int32_t>(n);
  const std::int64_t cap = max_buckets(n);
  Bucket* buckets = c.take<Bucket>(cap);
  std::int32_t* counts = c.take<std::int32_t>(cap + 1);

  // Bounds of the finite points.
  float lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
  std::int64_t finite = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    if (!finite3(in.x[i], in.y[i], in.z[i])) continue;
    ++finite;
    lo[0] = std::min(lo[0], in.x[i]);
    hi[0] = std::max(hi[0], in.x[i]);
    lo[1] = std::min(lo[1], in.y[i]);
    hi[1] = std::max(hi[1], in.y[i]);
    lo[2] = std::min(lo[2], in.z[i]);
    hi[2] = std::max(hi[2], in.z[i]);
  }
  if (finite == 0) {
    std::fill(out, out + k, 0);
    return k;
  }

  // A uniform grid over the bounds with about n / kBucketTarget cells.
  const double target = std::max<double>(1.0, static_cast<double>(finite) / kBucketTarget);
  double ext[3];
  double emax = 0;
  for (int a = 0; a < 3; ++a) {
    ext[a] = static_cast<double>(hi[a]) - lo[a];
    emax = std::max(emax, ext[a]);
  }
  std::int64_t g[3] = {1, 1, 1};
  if (emax > 0) {
    for (double& e : ext) e = std::max(e, emax * 1e-3);
    const double side = std::cbrt(ext[0] * ext[1] * ext[2] / target);
    for (int a = 0; a < 3; ++a) {
      g[a] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::ceil(ext[a] / side)), 1, 64);
    }
    while (g[0] * g[1] * g[2] > cap) {
      const int a = static_cast<int>(std::max_element(g, g + 3) - g);
      g[a] = std::max<std::int64_t>(1, g[a] / 2);
    }
  }
  const std::int64_t ncell = g[0] * g[1] * g[2];
  float inv[3];
  for (int a = 0; a < 3; ++a) {
    const float e = hi[a] - lo[a];
    inv[a] = e > 0 ? static_cast<float>(g[a]) / e : 0.0f;
  }
  auto cell_of = [&](std::int64_t i) {
    const float p[3] = {in.x[i], in.y[i], in.z[i]};
    std::int64_t id = 0;
    for (int a = 2; a >= 0; --a) {
      const std::int64_t q =
          std::clamp<std::int64_t>(static_cast<std::int64_t>((p[a] - lo[a]) * inv[a]), 0, g[a] - 1);
      id = id * g[a] + q;
    }
    return id;
  };

  // Stable counting sort of the finite points by cell: bucket order keeps index order.
  std::fill(counts, counts + ncell + 1, 0);
  for (std::int64_t i = 0; i < n; ++i) {
    if (finite3(in.x[i], in.y[i], in.z[i])) ++counts[cell_of(i) + 1];
  }
  for (std::int64_t b = 0; b < ncell; ++b) counts[b + 1] += counts[b];
  std::int64_t nb = 0;
  for (std::int64_t b = 0; b < ncell; ++b) {
    if (counts[b + 1] == counts[b]) continue;
    Bucket& bk = buckets[nb++];
    bk.begin = counts[b];
    bk.end = counts[b + 1];
  }
  // counts[b] is now the write cursor of cell b.
  for (std::int64_t i = 0; i < n; ++i) {
    if (!finite3(in.x[i], in.y[i], in.z[i])) continue;
    const std::int32_t pos = counts[cell_of(i)]++;
    px[pos] = in.x[i];
    py[pos] = in.y[i];
    pz[pos] = in.z[i];
    orig[pos] = static_cast<std::int32_t>(i);
    dist[pos] = kInf;
  }
  for (std::int64_t b = 0; b < nb; ++b) {
    Bucket& bk = buckets[b];
    for (int a = 0; a < 3; ++a) {
      bk.lo[a] = kInf;
      bk.hi[a] = -kInf;
    }
    for (std::int32_t j = bk.begin; j < bk.end; ++j) {
      bk.lo[0] = std::min(bk.lo[0], px[j]);
      bk.hi[0] = std::max(bk.hi[0], px[j]);
      bk.lo[1] = std::min(bk.lo[1], py[j]);
      bk.hi[1] = std::max(bk.hi[1], py[j]);
      bk.lo[2] = std::min(bk.lo[2], pz[j]);
      bk.hi[2] = std::max(bk.hi[2], pz[j]);
    }
    bk.max_dist = kInf;
    bk.arg = orig[bk.begin];
  }

  alignas(64) float iota[L];
  for (std::int64_t j = 0; j < L; ++j) iota[j] = static_cast<float>(j);
  const B lane = B::load_aligned(iota);

  out[0] = 0;
  std::int64_t last = 0;
  for (std::int64_t s = 1; s < k; ++s) {
    const float lx = in.x[last], ly = in.y[last], lz = in.z[last];
    const B bx(lx), by(ly), bz(lz);
    float best = -1.0f;
    std::int32_t best_i = 0;
    for (std::int64_t b = 0; b < nb; ++b) {
      Bucket& bk = buckets[b];
      // Squared distance from the pick to the box: a lower bound of every point's distance
      // under the same rounding (each |delta| is no larger, and rounding is monotonic).
      const float dx = lx < bk.lo[0] ? bk.lo[0] - lx : (lx > bk.hi[0] ? lx - bk.hi[0] : 0.0f);
      const float dy = ly < bk.lo[1] ? bk.lo[1] - ly : (ly > bk.hi[1] ? ly - bk.hi[1] : 0.0f);
      const float dz = lz < bk.lo[2] ? bk.lo[2] - lz : (lz > bk.hi[2] ? lz - bk.hi[2] : 0.0f);
      const float bound = dx * dx + dy * dy + dz * dz;
      if (!(bound >= bk.max_dist)) {
        // Update the bucket: new distances, and its max with the lowest position on ties.
        B vbest(-1.0f), vpos(static_cast<float>(bk.begin));
        std::int64_t j = bk.begin;
        for (; j + L <= bk.end; j += L) {
          const B ex = B::load_unaligned(px + j) - bx;
          const B ey = B::load_unaligned(py + j) - by;
          const B ez = B::load_unaligned(pz + j) - bz;
          const B d = ex * ex + ey * ey + ez * ez;
          B cur = B::load_unaligned(dist + j);
          cur = xsimd::select(d < cur, d, cur);
          cur.store_unaligned(dist + j);
          const auto better = cur > vbest;
          vbest = xsimd::select(better, cur, vbest);
          vpos = xsimd::select(better, B(static_cast<float>(j)) + lane, vpos);
        }
        alignas(64) float lb[L], lp[L];
        vbest.store_aligned(lb);
        vpos.store_aligned(lp);
        float m = -1.0f;
        std::int64_t mp = bk.begin;
        for (std::int64_t t = 0; t < L; ++t) {
          const std::int64_t p = static_cast<std::int64_t>(lp[t]);
          if (lb[t] > m || (lb[t] == m && p < mp)) {
            m = lb[t];
            mp = p;
          }
        }
        for (; j < bk.end; ++j) {  // the tail comes after every vector lane's points
          const float d = sq_dist(px[j], py[j], pz[j], lx, ly, lz);
          if (d < dist[j]) dist[j] = d;
          if (dist[j] > m) {
            m = dist[j];
            mp = j;
          }
        }
        bk.max_dist = m;
        bk.arg = orig[mp];
      }
      if (bk.max_dist > best || (bk.max_dist == best && bk.arg < best_i)) {
        best = bk.max_dist;
        best_i = bk.arg;
      }
    }
    out[s] = best_i;
    last = best_i;
  }
  return k;
}

}  // namespace gendp::kernels
