// Optimised float kernels against their scalar references on the machine it runs on
// (tests/aarch64/check.sh runs it natively and for aarch64 under qemu-user, where xsimd
// maps to NEON). Prints one line per kernel: whether the outputs match bit for bit, and a
// hash of the reference output so the two platforms can be compared too.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "kernels/backproject.h"
#include "kernels/ball_query.h"
#include "kernels/bilinear_sample.h"
#include "kernels/farthest_point_sampling.h"
#include "kernels/project_points.h"
#include "kernels/voxel_grid.h"
#include "tests/aarch64/check_support.h"

namespace {
using namespace gendp;
using namespace gendp::kernels;

using check::Lcg;

using check::fnv1a;

int failures = 0;

template <class T>
void report(const char* name, const std::vector<T>& ref, const std::vector<T>& opt) {
  const bool same =
      ref.size() == opt.size() &&
      (ref.empty() || std::memcmp(ref.data(), opt.data(), ref.size() * sizeof(T)) == 0);
  if (!same) ++failures;
  std::printf("%-20s %-9s ref %016llx\n", name, same ? "identical" : "DIFFERS",
              static_cast<unsigned long long>(fnv1a(ref)));
}

template <class T>
void append(std::vector<T>& all, const std::vector<T>& part) {
  all.insert(all.end(), part.begin(), part.end());
}

}  // namespace

int main() {
  Lcg rng{7};
  const int w = 77, h = 45, n = w * h;  // not multiples of any SIMD width
  BackprojectParams bp;
  bp.width = w;
  bp.height = h;
  bp.intrinsics = {60.5f, 61.25f, 38.0f, 22.5f};
  const float r[9] = {0.6f, 0.0f, 0.8f, 0.0f, 1.0f, 0.0f, -0.8f, 0.0f, 0.6f};
  for (int i = 0; i < 9; ++i) bp.cam_to_world.r[i] = r[i];
  bp.cam_to_world.t[0] = 0.125f;
  bp.workspace = Box3{{-0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 1.5f}};
  std::vector<std::uint16_t> depth(n);
  for (auto& d : depth)
    d = static_cast<std::uint16_t>(rng.next() % 6 ? 300 + rng.next() % 1200 : 0);

  std::vector<float> x[2], y[2], z[2];
  std::vector<std::uint8_t> valid[2];
  for (int k = 0; k < 2; ++k) {
    x[k].resize(n), y[k].resize(n), z[k].resize(n), valid[k].resize(n);
    (k ? backproject : backproject_ref)(bp, depth.data(), x[k].data(), y[k].data(), z[k].data(),
                                        valid[k].data());
  }
  std::vector<float> bp_ref = x[0], bp_opt = x[1];
  append(bp_ref, y[0]), append(bp_ref, z[0]), append(bp_opt, y[1]), append(bp_opt, z[1]);
  report("backproject.xyz", bp_ref, bp_opt);
  report("backproject.valid", valid[0], valid[1]);

  // Projection of the back-projected cloud plus random points into the same camera.
  const int m = 1001;
  std::vector<float> px(m), py(m), pz(m);
  for (int i = 0; i < m; ++i) {
    px[i] = rng.uniform(-0.6f, 1.2f);
    py[i] = rng.uniform(-0.6f, 1.2f);
    pz[i] = rng.uniform(-0.2f, 1.7f);
  }
  ViewProjection view{w, h, bp.intrinsics, {}, 0.001f};
  // world_to_cam = inverse(cam_to_world): R^T, -R^T t.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) view.world_to_cam.r[i * 3 + j] = r[j * 3 + i];
  for (int i = 0; i < 3; ++i) view.world_to_cam.t[i] = -view.world_to_cam.r[i * 3 + 0] * 0.125f;
  std::vector<float> proj[2], feats[2];
  const int C = 37, gh = 9, gw = 15;
  std::vector<float> grid(gh * gw * C);
  for (auto& g : grid) g = rng.uniform(-1.0f, 2.0f);
  for (int k = 0; k < 2; ++k) {
    std::vector<float> u(m), v(m), zc(m), dp(m);
    const PointsView pts{px.data(), py.data(), pz.data(), m};
    (k ? project_points : project_points_ref)(view, depth.data(), pts,
                                              {u.data(), v.data(), zc.data(), dp.data()});
    proj[k] = u, append(proj[k], v), append(proj[k], zc), append(proj[k], dp);
    feats[k].resize(m * C);
    // Always sample the reference projection so the two sampling paths see the same input.
    const float* su = k ? proj[0].data() : u.data();
    const float* sv = k ? proj[0].data() + m : v.data();
    (k ? sample_bilinear : sample_bilinear_ref)(FeatureGridView{grid.data(), gh, gw, C}, w, h, su,
                                                sv, m, feats[k].data());
  }
  report("project_points", proj[0], proj[1]);
  report("sample_bilinear", feats[0], feats[1]);

  // Voxel grid, FPS and ball query over a clustered cloud.
  const int nc = 3000;
  std::vector<float> cx(nc), cy(nc), cz(nc);
  for (int i = 0; i < nc; ++i) {
    const float base = static_cast<float>(i % 5) * 0.0625f;
    cx[i] = base + rng.uniform(0.0f, 0.03125f);
    cy[i] = rng.uniform(-0.25f, 0.5f);
    cz[i] = rng.uniform(0.0f, 0.125f);
  }
  const PointsView cloud{cx.data(), cy.data(), cz.data(), nc};
  VoxelGridParams vp;
  vp.voxel_size = 0.0078125f;
  vp.bounds = Box3{{-0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 0.5f}};
  std::vector<float> vox[2];
  std::vector<std::uint32_t> vscratch(voxel_downsample_scratch_u32(nc));
  for (int k = 0; k < 2; ++k) {
    std::vector<float> ox(nc), oy(nc), oz(nc);
    const auto kept = (k ? voxel_downsample : voxel_downsample_ref)(
        vp, cloud, {ox.data(), oy.data(), oz.data(), nc}, vscratch.data());
    ox.resize(kept), oy.resize(kept), oz.resize(kept);
    vox[k] = ox, append(vox[k], oy), append(vox[k], oz);
  }
  report("voxel_downsample", vox[0], vox[1]);

  std::vector<std::int32_t> pick[2] = {std::vector<std::int32_t>(512),
                                       std::vector<std::int32_t>(512)};
  std::vector<float> dist(nc);
  std::vector<std::byte> fscratch(fps_scratch_bytes(nc) + 64);
  void* aligned = reinterpret_cast<void*>((reinterpret_cast<std::uintptr_t>(fscratch.data()) + 63) &
                                          ~std::uintptr_t{63});
  fps_ref(cloud, 512, pick[0].data(), dist.data());
  fps(cloud, 512, pick[1].data(), aligned);
  report("fps", pick[0], pick[1]);

  std::vector<float> qx(512), qy(512), qz(512);
  for (int i = 0; i < 512; ++i)
    qx[i] = cx[pick[0][i]], qy[i] = cy[pick[0][i]], qz[i] = cz[pick[0][i]];
  std::vector<std::int32_t> idx[2] = {std::vector<std::int32_t>(512 * 32),
                                      std::vector<std::int32_t>(512 * 32)};
  const BallQueryParams bq{0.04f, 32, BallQueryPadding::kMinusOne};
  ball_query_ref(bq, cloud, PointsView{qx.data(), qy.data(), qz.data(), 512}, idx[0].data(),
                 nullptr);
  ball_query(bq, cloud, PointsView{qx.data(), qy.data(), qz.data(), 512}, idx[1].data(), nullptr);
  report("ball_query", idx[0], idx[1]);
  return failures == 0 ? 0 : 1;
}
