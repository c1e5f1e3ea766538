#include "kernels/field_fusion.h"

#include <algorithm>
#include <cmath>

#include "kernels/bilinear_corners.h"
#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

constexpr std::int64_t B = kFieldFusionBlock;

struct BlockScratch {
  float* u;
  float* v;
  float* z;
  float* d;
  float* w;  // weight per (view, point); 0 for an invalid view
  float* row;
};

BlockScratch carve(float* s, int num_views) {
  const std::int64_t vb = static_cast<std::int64_t>(num_views) * B;
  return {s, s + vb, s + 2 * vb, s + 3 * vb, s + 4 * vb, s + 5 * vb};
}

// Validity, weights and fused distance of one block; identical code for both paths.
// Returns nothing; writes w (V x B), distance and valid count per point.
template <bool kWeights>
void weigh_block(const FieldViewInput* views, int num_views, float mu, std::int64_t n,
                 const BlockScratch& s, float* distance, std::int32_t* count_out,
                 std::int32_t* counts) {
  for (std::int64_t i = 0; i < n; ++i) {
    std::int32_t count = 0;
    float dsum = 0.0f;
    for (int v = 0; v < num_views; ++v) {
      const std::int64_t j = v * B + i;
      float w = 0.0f;
      if (views[v].depth) {
        const float dp = s.d[j], zc = s.z[j];
        const float dist = dp - zc;
        if (dp > 0.0f && zc > 0.0f && dist > -mu) {
          ++count;
          dsum += std::min(std::max(dist, -mu), mu);
          if constexpr (kWeights) w = std::exp(std::min(mu - std::fabs(dist), 0.0f) / mu);
        }
      }
      s.w[j] = w;  // 0 for an invalid view: nothing is sampled from it
    }
    distance[i] = count > 0 ? dsum / (static_cast<float>(count) + 1e-6f) : 1e3f;
    if (count_out) count_out[i] = count;
    counts[i] = count;
  }
}

using bilinear::corner_scale;
using bilinear::Corners;
using bilinear::corners_at;

template <bool kSimd>
void run(const FieldViewInput* views, int num_views, int dim, float mu, PointsView points,
         FieldFusionOutput out, float* scratch) {
  const BlockScratch s = carve(scratch, num_views);
  std::int32_t counts[B];
  for (std::int64_t b0 = 0; b0 < points.n; b0 += B) {
    const std::int64_t n = std::min(B, points.n - b0);
    const PointsView blk{points.x + b0, points.y + b0, points.z + b0, n};
    for (int v = 0; v < num_views; ++v) {
      if (!views[v].depth) continue;
      const ProjectedPoints pp{s.u + v * B, s.v + v * B, s.z + v * B, s.d + v * B};
      if (kSimd) {
        project_points(views[v].projection, views[v].depth, blk, pp);
      } else {
        project_points_ref(views[v].projection, views[v].depth, blk, pp);
      }
    }
    std::int32_t* count_out = out.valid_views ? out.valid_views + b0 : nullptr;
    if (!out.features || dim <= 0) {  // distance only: the weights are not needed
      weigh_block<false>(views, num_views, mu, n, s, out.distance + b0, count_out, counts);
      continue;
    }
    weigh_block<true>(views, num_views, mu, n, s, out.distance + b0, count_out, counts);
    for (std::int64_t i = 0; i < n; ++i) {
      float* o = out.features + (b0 + i) * dim;
      if (counts[i] == 0) {
        std::fill(o, o + dim, 0.0f);
        continue;
      }
      const float denom = static_cast<float>(counts[i]) + 1e-6f;
      if constexpr (!kSimd) {
        std::fill(o, o + dim, 0.0f);
        for (int v = 0; v < num_views; ++v) {
          const std::int64_t j = v * B + i;
          if (s.w[j] == 0.0f) continue;
          const FeatureGridView& g = views[v].features;
          sample_bilinear_ref(g, views[v].projection.width, views[v].projection.height, &s.u[j],
                              &s.v[j], 1, s.row);
          for (int ch = 0; ch < dim; ++ch) o[ch] += s.w[j] * s.row[ch];
        }
        for (int ch = 0; ch < dim; ++ch) o[ch] = o[ch] / denom;
      } else {
        using FB = FloatBatch;
        constexpr int L = static_cast<int>(kFloatLanes);
        Corners cs[8];
        float ws[8];
        int nv = 0;
        // Views beyond 8 are rare; fall back to the per-view pass for them.
        for (int v = 0; v < num_views && nv < 8; ++v) {
          const std::int64_t j = v * B + i;
          if (s.w[j] == 0.0f) continue;
          const FeatureGridView& g = views[v].features;
          cs[nv] = corners_at(g, corner_scale(g.w, views[v].projection.width),
                              corner_scale(g.h, views[v].projection.height), s.u[j], s.v[j]);
          ws[nv++] = s.w[j];
        }
        int ch = 0;
        for (; ch + L <= dim; ch += L) {
          FB acc(0.0f);
          for (int k = 0; k < nv; ++k) {
            FB fv(0.0f);
            for (int c = 0; c < 4; ++c) {
              if (cs[k].f[c]) fv = fv + FB(cs[k].w[c]) * FB::load_unaligned(cs[k].f[c] + ch);
            }
            acc = acc + FB(ws[k]) * fv;
          }
          acc.store_unaligned(o + ch);
        }
        for (; ch < dim; ++ch) {
          float acc = 0.0f;
          for (int k = 0; k < nv; ++k) {
            float fv = 0.0f;
            for (int c = 0; c < 4; ++c) {
              if (cs[k].f[c]) fv += cs[k].w[c] * cs[k].f[c][ch];
            }
            acc += ws[k] * fv;
          }
          o[ch] = acc;
        }
        // Views past the eighth valid one, in order (same per-element sequence).
        int seen = 0;
        for (int v = 0; v < num_views; ++v) {
          const std::int64_t j = v * B + i;
          if (s.w[j] == 0.0f) continue;
          if (seen++ < 8) continue;
          const FeatureGridView& g = views[v].features;
          sample_bilinear(g, views[v].projection.width, views[v].projection.height, &s.u[j],
                          &s.v[j], 1, s.row);
          for (int c2 = 0; c2 < dim; ++c2) o[c2] += s.w[j] * s.row[c2];
        }
        const FB dn(denom);
        ch = 0;
        for (; ch + L <= dim; ch += L) {
          div_exact(FB::load_unaligned(o + ch), dn).store_unaligned(o + ch);
        }
        for (; ch < dim; ++ch) o[ch] = o[ch] / denom;
      }
    }
  }
}

}  // namespace

void field_fusion_ref(const FieldViewInput* views, int num_views, int dim, float mu,
                      PointsView points, FieldFusionOutput out, float* scratch) {
  run<false>(views, num_views, dim, mu, points, out, scratch);
}

void field_fusion(const FieldViewInput* views, int num_views, int dim, float mu, PointsView points,
                  FieldFusionOutput out, float* scratch) {
  run<true>(views, num_views, dim, mu, points, out, scratch);
}

}  // namespace gendp::kernels
