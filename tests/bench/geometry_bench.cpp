// Point-cloud kernels at the sizes of the GenDP pipeline (spec §1, §4), reference vs
// optimised, single thread.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/backproject.h"
#include "kernels/ball_query.h"
#include "kernels/bilinear_sample.h"
#include "kernels/farthest_point_sampling.h"
#include "kernels/project_points.h"
#include "kernels/voxel_grid.h"
#include "tests/support/test_data.h"

namespace {
using namespace gendp::kernels;

constexpr int kViews = 4, kW = 320, kH = 240;

// Four cameras around the workspace (left/right × bottom/top), looking at its centre; the
// depth is ray-cast against the table plane z = 0 and a 0.2 m box standing on it, with
// 2 mm noise and a missing reading every 37th pixel.
struct DepthScene {
  DepthScene() : depth(kViews * kW * kH) {
    std::mt19937 rng(5);
    std::normal_distribution<float> noise(0.0f, 2.0f);
    const float target[3] = {0.0f, 0.1f, 0.1f};
    const float eye[kViews][3] = {
        {-0.6f, -0.5f, 0.35f}, {0.6f, -0.5f, 0.35f}, {-0.5f, -0.4f, 0.8f}, {0.5f, -0.4f, 0.8f}};
    for (int v = 0; v < kViews; ++v) {
      BackprojectParams p;
      p.width = kW;
      p.height = kH;
      p.intrinsics = {300.0f, 300.0f, 160.0f, 120.0f};
      float zc[3], xc[3], yc[3];
      float norm = 0;
      for (int a = 0; a < 3; ++a) norm += (target[a] - eye[v][a]) * (target[a] - eye[v][a]);
      for (int a = 0; a < 3; ++a) zc[a] = (target[a] - eye[v][a]) / std::sqrt(norm);
      // x = z × up (right), y = z × x (down): the OpenCV camera convention.
      xc[0] = zc[1];
      xc[1] = -zc[0];
      xc[2] = 0;
      const float nx = std::sqrt(xc[0] * xc[0] + xc[1] * xc[1]);
      xc[0] /= nx;
      xc[1] /= nx;
      yc[0] = zc[1] * xc[2] - zc[2] * xc[1];
      yc[1] = zc[2] * xc[0] - zc[0] * xc[2];
      yc[2] = zc[0] * xc[1] - zc[1] * xc[0];
      for (int a = 0; a < 3; ++a) {
        p.cam_to_world.r[a * 3 + 0] = xc[a];
        p.cam_to_world.r[a * 3 + 1] = yc[a];
        p.cam_to_world.r[a * 3 + 2] = zc[a];
        p.cam_to_world.t[a] = eye[v][a];
      }
      p.workspace = Box3{{-0.35f, -0.3f, 0.01f}, {0.35f, 0.5f, 0.5f}};
      params[v] = p;
      for (int i = 0; i < kW * kH; ++i) {
        const float ru = (i % kW - 160.0f) / 300.0f, rv = (i / kW - 120.0f) / 300.0f;
        float d[3];
        for (int a = 0; a < 3; ++a) d[a] = xc[a] * ru + yc[a] * rv + zc[a];
        // Ray (eye + t d): t is the camera depth because d's camera z is 1.
        float t = d[2] < 0 ? -eye[v][2] / d[2] : 0.0f;                 // the table
        const float tb = d[2] < 0 ? (0.2f - eye[v][2]) / d[2] : 0.0f;  // the box top
        const float bx = eye[v][0] + tb * d[0], by = eye[v][1] + tb * d[1];
        if (tb > 0 && std::abs(bx) < 0.1f && std::abs(by - 0.1f) < 0.1f) t = tb;
        const float mm = t * 1000.0f + noise(rng);
        depth[v * kW * kH + i] =
            (i % 37 == 0 || !(mm > 0) || mm > 4000) ? 0 : static_cast<std::uint16_t>(mm);
      }
    }
  }
  BackprojectParams params[kViews];
  std::vector<std::uint16_t> depth;
};

const DepthScene& scene() {
  static const DepthScene s;
  return s;
}

using gendp::test::Cloud;

// Points on the surfaces of a few objects on a table, inside the hang-mug workspace.
Cloud surface_cloud(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Cloud c(n);
  for (int i = 0; i < n; ++i) {
    const int obj = static_cast<int>(rng() % 5);
    if (obj == 4) {  // the table
      c.x[i] = -0.35f + 0.7f * u(rng);
      c.y[i] = -0.3f + 0.8f * u(rng);
      c.z[i] = 0.012f;
      continue;
    }
    const float size = 0.06f + 0.03f * obj;
    const int face = static_cast<int>(rng() % 3);
    float p[3] = {u(rng) * size, u(rng) * size, u(rng) * size};
    p[face] = (rng() % 2) * size;
    c.x[i] = -0.25f + 0.15f * obj + p[0];
    c.y[i] = -0.1f + 0.1f * obj + p[1];
    c.z[i] = 0.012f + p[2];
  }
  return c;
}

template <int Path>  // 0 reference, 1 SIMD, 2 fixed point
void BM_Backproject4x240x320(benchmark::State& state) {
  const DepthScene& s = scene();
  const int n = kW * kH;
  std::vector<float> x(n), y(n), z(n);
  std::vector<std::int32_t> qx(n), qy(n), qz(n), ax(3 * kViews * kW), ay(3 * kViews * kH);
  std::vector<std::uint8_t> valid(n);
  BackprojectFixedParams f[kViews];
  for (int v = 0; v < kViews; ++v)
    f[v] = prepare_backproject_fixed(s.params[v], &ax[3 * v * kW], &ay[3 * v * kH]);
  for (auto _ : state) {
    for (int v = 0; v < kViews; ++v) {
      const std::uint16_t* d = s.depth.data() + v * n;
      if constexpr (Path == 0)
        backproject_ref(s.params[v], d, x.data(), y.data(), z.data(), valid.data());
      if constexpr (Path == 1)
        backproject(s.params[v], d, x.data(), y.data(), z.data(), valid.data());
      if constexpr (Path == 2)
        backproject_fixed(f[v], d, qx.data(), qy.data(), qz.data(), valid.data());
      benchmark::DoNotOptimize(valid.data());
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kViews * n);
  std::int64_t kept = 0;
  for (int v = 0; v < kViews; ++v) {
    backproject(s.params[v], s.depth.data() + v * n, x.data(), y.data(), z.data(), valid.data());
    for (auto b : valid) kept += b;
  }
  state.counters["in_workspace"] = static_cast<double>(kept) / (kViews * n);
}
BENCHMARK(BM_Backproject4x240x320<0>)
    ->Name("Backproject4x240x320/ref")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Backproject4x240x320<1>)
    ->Name("Backproject4x240x320/simd")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Backproject4x240x320<2>)
    ->Name("Backproject4x240x320/fixed")
    ->Unit(benchmark::kMicrosecond);

template <bool Fast>
void BM_Fps50000to1000(benchmark::State& state) {
  const Cloud c = surface_cloud(50000, 7);
  std::vector<std::int32_t> out(1000);
  std::vector<float> dist(50000);
  gendp::test::AlignedScratch scratch(fps_scratch_bytes(50000));
  void* aligned = scratch.get();
  for (auto _ : state) {
    if constexpr (Fast) {
      fps(c.view(), 1000, out.data(), aligned);
    } else {
      fps_ref(c.view(), 1000, out.data(), dist.data());
    }
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_Fps50000to1000<false>)->Name("Fps50000to1000/ref")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fps50000to1000<true>)->Name("Fps50000to1000/fast")->Unit(benchmark::kMillisecond);

template <int Path>  // 0 reference, 1 SIMD, 2 fixed SIMD, 3 fixed reference
void BM_BallQuery512x32of4000(benchmark::State& state) {
  const Cloud pts = surface_cloud(4000, 8);
  // Centroids as SA1 picks them: FPS of the cloud.
  std::vector<std::int32_t> pick(512);
  std::vector<float> dist(4000);
  fps_ref(pts.view(), 512, pick.data(), dist.data());
  Cloud cen(512);
  for (int i = 0; i < 512; ++i) {
    cen.x[i] = pts.x[pick[i]];
    cen.y[i] = pts.y[pick[i]];
    cen.z[i] = pts.z[pick[i]];
  }
  std::vector<std::int32_t> fx[2][3];
  const Cloud* src[2] = {&pts, &cen};
  for (int s = 0; s < 2; ++s) {
    for (int a = 0; a < 3; ++a) fx[s][a].resize(src[s]->x.size());
    for (std::size_t i = 0; i < src[s]->x.size(); ++i) {
      fx[s][0][i] = to_ball_query_units(src[s]->x[i]);
      fx[s][1][i] = to_ball_query_units(src[s]->y[i]);
      fx[s][2][i] = to_ball_query_units(src[s]->z[i]);
    }
  }
  const FixedPointsView fp{fx[0][0].data(), fx[0][1].data(), fx[0][2].data(), 4000};
  const FixedPointsView fc{fx[1][0].data(), fx[1][1].data(), fx[1][2].data(), 512};
  std::vector<std::int32_t> idx(512 * 32), count(512);
  const BallQueryParams p{0.04f, 32};
  const BallQueryFixedParams q{640, 32};
  for (auto _ : state) {
    if constexpr (Path == 0) ball_query_ref(p, pts.view(), cen.view(), idx.data(), count.data());
    if constexpr (Path == 1) ball_query(p, pts.view(), cen.view(), idx.data(), count.data());
    if constexpr (Path == 2) ball_query_fixed(q, fp, fc, idx.data(), count.data());
    if constexpr (Path == 3) ball_query_fixed_ref(q, fp, fc, idx.data(), count.data());
    benchmark::DoNotOptimize(idx.data());
  }
}
BENCHMARK(BM_BallQuery512x32of4000<0>)
    ->Name("BallQuery512x32of4000/ref")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BallQuery512x32of4000<1>)
    ->Name("BallQuery512x32of4000/simd")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BallQuery512x32of4000<3>)
    ->Name("BallQueryFixed512x32of4000/ref")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BallQuery512x32of4000<2>)
    ->Name("BallQueryFixed512x32of4000/simd")
    ->Unit(benchmark::kMicrosecond);

template <bool Fast>
void BM_Voxel2mm100k(benchmark::State& state) {
  const Cloud in = surface_cloud(100000, 9);
  Cloud out(100000);
  std::vector<std::uint32_t> scratch(voxel_downsample_scratch_u32(100000));
  VoxelGridParams p;
  p.voxel_size = 0.002f;
  p.bounds = Box3{{-0.35f, -0.3f, 0.01f}, {0.35f, 0.5f, 0.5f}};
  std::int64_t kept = 0;
  for (auto _ : state) {
    kept = Fast ? voxel_downsample(p, in.view(), out.span(), scratch.data())
                : voxel_downsample_ref(p, in.view(), out.span(), scratch.data());
    benchmark::DoNotOptimize(out.x.data());
  }
  state.counters["kept"] = static_cast<double>(kept);
}
BENCHMARK(BM_Voxel2mm100k<false>)->Name("Voxel2mm100k/ref")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Voxel2mm100k<true>)->Name("Voxel2mm100k/radix")->Unit(benchmark::kMicrosecond);

template <bool Fast>
void BM_ProjectSample4000x4views(benchmark::State& state) {
  const DepthScene& s = scene();
  const Cloud pts = surface_cloud(4000, 10);
  const int C = 384, gh = 24, gw = 32;
  std::vector<float> feat(gh * gw * C, 0.5f), out(4000 * C), u(4000), v(4000), zc(4000), dp(4000);
  const FeatureGridView g{feat.data(), gh, gw, C};
  ViewProjection views[kViews];
  for (int i = 0; i < kViews; ++i) {
    views[i].width = kW;
    views[i].height = kH;
    views[i].intrinsics = s.params[i].intrinsics;
    const Pose& c2w = s.params[i].cam_to_world;
    for (int r = 0; r < 3; ++r) {
      for (int cc = 0; cc < 3; ++cc) views[i].world_to_cam.r[r * 3 + cc] = c2w.r[cc * 3 + r];
      views[i].world_to_cam.t[r] = -(c2w.r[0 * 3 + r] * c2w.t[0] + c2w.r[1 * 3 + r] * c2w.t[1] +
                                     c2w.r[2 * 3 + r] * c2w.t[2]);
    }
  }
  for (auto _ : state) {
    for (int i = 0; i < kViews; ++i) {
      const std::uint16_t* d = s.depth.data() + i * kW * kH;
      const ProjectedPoints pp{u.data(), v.data(), zc.data(), dp.data()};
      if constexpr (Fast) {
        project_points(views[i], d, pts.view(), pp);
        sample_bilinear(g, kW, kH, u.data(), v.data(), 4000, out.data());
      } else {
        project_points_ref(views[i], d, pts.view(), pp);
        sample_bilinear_ref(g, kW, kH, u.data(), v.data(), 4000, out.data());
      }
      benchmark::DoNotOptimize(out.data());
    }
  }
  // How many points land inside the image: the sampling cost depends on it.
  std::int64_t inside = 0;
  for (int i = 0; i < kViews; ++i) {
    project_points(views[i], s.depth.data() + i * kW * kH, pts.view(),
                   {u.data(), v.data(), zc.data(), dp.data()});
    for (int p = 0; p < 4000; ++p)
      inside += (u[p] >= 0 && u[p] <= kW - 1 && v[p] >= 0 && v[p] <= kH - 1);
  }
  state.counters["in_image"] = static_cast<double>(inside) / (kViews * 4000.0);
}
BENCHMARK(BM_ProjectSample4000x4views<false>)
    ->Name("ProjectSample4000x4viewsC384/ref")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ProjectSample4000x4views<true>)
    ->Name("ProjectSample4000x4viewsC384/simd")
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
