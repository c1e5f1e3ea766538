#include "kernels/project_points.h"

#include <cmath>
#include <limits>

#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Nearest-pixel depth; every comparison is false for NaN, so NaN lands outside.
inline float lookup_depth(const ViewProjection& view, const std::uint16_t* depth, float u, float v,
                          float zc) {
  const float fu = u + 0.5f, fv = v + 0.5f;
  if (!(zc > 0.0f) || !(fu >= 0.0f) || !(fv >= 0.0f) || !(fu < static_cast<float>(view.width)) ||
      !(fv < static_cast<float>(view.height))) {
    return 0.0f;
  }
  const int iu = static_cast<int>(fu), iv = static_cast<int>(fv);  // floor: both >= 0
  return static_cast<float>(depth[static_cast<std::int64_t>(iv) * view.width + iu]) *
         view.depth_scale;
}

inline void project_one(const ViewProjection& view, const std::uint16_t* depth, float px, float py,
                        float pz, float* u, float* v, float* z_cam, float* d_pix) {
  const float* r = view.world_to_cam.r;
  const float* t = view.world_to_cam.t;
  const Intrinsics& k = view.intrinsics;
  const float cx = r[0] * px + r[1] * py + r[2] * pz + t[0];
  const float cy = r[3] * px + r[4] * py + r[5] * pz + t[1];
  const float cz = r[6] * px + r[7] * py + r[8] * pz + t[2];
  const bool front = cz > 0.0f;
  const float uu = front ? k.fx * cx / cz + k.cx : kNaN;
  const float vv = front ? k.fy * cy / cz + k.cy : kNaN;
  *u = uu;
  *v = vv;
  *z_cam = cz;
  *d_pix = lookup_depth(view, depth, uu, vv, cz);
}

}  // namespace

void project_points_ref(const ViewProjection& view, const std::uint16_t* depth, PointsView points,
                        ProjectedPoints out) {
  for (std::int64_t i = 0; i < points.n; ++i) {
    project_one(view, depth, points.x[i], points.y[i], points.z[i], out.u + i, out.v + i,
                out.z_cam + i, out.d_pix + i);
  }
}

void project_points(const ViewProjection& view, const std::uint16_t* depth, PointsView points,
                    ProjectedPoints out) {
  using B = FloatBatch;
  constexpr std::int64_t L = static_cast<std::int64_t>(kFloatLanes);
  const float* r = view.world_to_cam.r;
  const float* t = view.world_to_cam.t;
  const Intrinsics& k = view.intrinsics;
  const B zero(0.0f), nan(kNaN), fx(k.fx), fy(k.fy), kcx(k.cx), kcy(k.cy);
  std::int64_t i = 0;
  for (; i + L <= points.n; i += L) {
    const B px = B::load_unaligned(points.x + i);
    const B py = B::load_unaligned(points.y + i);
    const B pz = B::load_unaligned(points.z + i);
    const B cx = B(r[0]) * px + B(r[1]) * py + B(r[2]) * pz + B(t[0]);
    const B cy = B(r[3]) * px + B(r[4]) * py + B(r[5]) * pz + B(t[1]);
    const B cz = B(r[6]) * px + B(r[7]) * py + B(r[8]) * pz + B(t[2]);
    const auto front = cz > zero;
    xsimd::select(front, div_exact(fx * cx, cz) + kcx, nan).store_unaligned(out.u + i);
    xsimd::select(front, div_exact(fy * cy, cz) + kcy, nan).store_unaligned(out.v + i);
    cz.store_unaligned(out.z_cam + i);
    // The depth gather stays scalar: it is a table lookup, not arithmetic.
    for (std::int64_t j = i; j < i + L; ++j) {
      out.d_pix[j] = lookup_depth(view, depth, out.u[j], out.v[j], out.z_cam[j]);
    }
  }
  for (; i < points.n; ++i) {
    project_one(view, depth, points.x[i], points.y[i], points.z[i], out.u + i, out.v + i,
                out.z_cam + i, out.d_pix + i);
  }
}

}  // namespace gendp::kernels
