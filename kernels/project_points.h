#pragma once
// Projection of M world points into one calibrated view, with the nearest-pixel depth
// lookup the semantic field needs (spec §1.8):
//   camera point  c = T_cam<-world p;  u = fx * c.x / c.z + cx,  v = fy * c.y / c.z + cy
//   d_pix         = depth at pixel (floor(u + 0.5), floor(v + 0.5)) * depth_scale
// Results per point:
//   z_cam  camera-frame depth c.z (metres), any sign;
//   u, v   pixel coordinates; NaN when c.z <= 0 (behind or on the camera plane) or the
//          point is not finite, so any later sample of them returns zeros;
//   d_pix  0 when the pixel is outside the image, the depth reading is 0, c.z <= 0, or the
//          point is not finite.
// projection_ref is the plain reference; project_points runs the arithmetic in SIMD with
// the same operation order (bit-identical results). M = 0 is a no-op.
#include <cstdint>

#include "kernels/geometry.h"

namespace gendp::kernels {

struct ViewProjection {
  int width = 0, height = 0;  // of the depth image
  Intrinsics intrinsics;
  Pose world_to_cam;  // the recorded world-in-camera extrinsic
  float depth_scale = 0.001f;
};

struct ProjectedPoints {
  float* u = nullptr;
  float* v = nullptr;
  float* z_cam = nullptr;
  float* d_pix = nullptr;
};

void project_points_ref(const ViewProjection& view, const std::uint16_t* depth, PointsView points,
                        ProjectedPoints out);
void project_points(const ViewProjection& view, const std::uint16_t* depth, PointsView points,
                    ProjectedPoints out);

}  // namespace gendp::kernels
