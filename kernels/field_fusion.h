#pragma once
// Field evaluation of D3Fields / GenDP (spec §1.8) at M world points over V views:
//   per view v (skipped when its depth is null, i.e. the view is missing this step):
//     project p (kernels/project_points.h): pixel (u, v), camera depth z, nearest-pixel
//     depth d_pix (0 outside the image or for a zero reading);
//     dist_v   = d_pix - z;
//     valid_v  = d_pix > 0 and z > 0 and dist_v > -mu;
//     weight_v = exp(min(mu - |dist_v|, 0) / mu);
//     f_v      = bilinear sample of the view's feature grid at (u, v)
//                (kernels/bilinear_sample.h: align corners, zero outside);
//   count    = sum_v valid_v
//   distance = sum_v valid_v * clamp(dist_v, -mu, mu) / (count + 1e-6)   (1e3 when count = 0)
//   feature  = sum_v valid_v * weight_v * f_v / (count + 1e-6)           (0 when count = 0)
// The denominator counts valid views; it is not the weight sum (the authors' formula).
// Sums run over views in index order; an invalid view contributes nothing (its feature
// grid is not read, so NaN features of an unseen view cannot leak in; the same holds for a
// valid view whose weight underflows to 0, which adds exactly 0). A non-finite point
// projects to NaN pixels and is invalid in every view.
//
// features = null in the output skips the feature part (the surface filter needs only the
// distance). field_fusion_ref is the plain reference; field_fusion runs the projection and
// the channel accumulation in SIMD with the same operation order per element, so both give
// bit-identical results (weights use std::exp in both). Points are processed in blocks of
// kFieldFusionBlock; M = 0 is a no-op.
#include <cstddef>
#include <cstdint>

#include "kernels/bilinear_sample.h"
#include "kernels/geometry.h"
#include "kernels/project_points.h"

namespace gendp::kernels {

inline constexpr std::int64_t kFieldFusionBlock = 128;

struct FieldViewInput {
  ViewProjection projection;
  const std::uint16_t* depth = nullptr;  // projection.width * height; null = missing view
  FeatureGridView features;              // channels = D; read only when features are wanted
};

struct FieldFusionOutput {
  float* distance = nullptr;            // M
  std::int32_t* valid_views = nullptr;  // M, may be null
  float* features = nullptr;            // M x D, row per point; null = distance only
};

// Scratch for either path, in floats: per-view projections and weights of one block, and
// one feature row.
inline std::size_t field_fusion_scratch_floats(int num_views, int dim) {
  return static_cast<std::size_t>(5 * num_views) * kFieldFusionBlock +
         static_cast<std::size_t>(dim > 0 ? dim : 0);
}

void field_fusion_ref(const FieldViewInput* views, int num_views, int dim, float mu,
                      PointsView points, FieldFusionOutput out, float* scratch);
void field_fusion(const FieldViewInput* views, int num_views, int dim, float mu, PointsView points,
                  FieldFusionOutput out, float* scratch);

}  // namespace gendp::kernels
