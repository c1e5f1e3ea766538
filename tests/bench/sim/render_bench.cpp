// Twin rendering speed: the 4 spec views at 240 x 320 of a hang-mug scene (table, mug, mug
// tree, a 10-link arm stand-in of lathed links), single thread. Budget: <= 5 ms per view so
// 4 views fit a 30 policy-steps/s twin with physics.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "sim_bullet/camera_rig.h"
#include "sim_bullet/object_catalog.h"
#include "sim_bullet/rasterizer.h"
#include "sim_bullet/twin_parts_backbone.h"

namespace {

using namespace gendp::sim;

struct BenchScene {
  ObjectCatalog catalog;
  ObjectInstance mug = catalog.make("mug_train_00");
  ObjectInstance tree = catalog.make("mug_tree_train_00");
  ObjectInstance pencil = catalog.make("pencil_train_00");
  TriangleMesh table =
      make_box({0.6, 0.6, 0.05}, kPartTable, Material{{160, 140, 120}, {}, Pattern::kSolid, 0.01f});
  std::vector<TriangleMesh> links;
  Scene scene;
  std::vector<CameraModel> cams = make_camera_rig();

  BenchScene() {
    LatheProfile link;
    link.points = {{0.0, -0.06}, {0.04, -0.05}, {0.05, 0.0}, {0.04, 0.05}, {0.0, 0.06}};
    link.labels = {kPartRobot, kPartRobot, kPartRobot, kPartRobot};
    for (int i = 0; i < 10; ++i)
      links.push_back(make_lathe(link, 24, Material{{235, 235, 235}, {}, Pattern::kSolid, 0.01f}));
    scene.objects.push_back({&table, RigidTransform::translation({0, 0, -0.05}), 1});
    scene.objects.push_back({&mug.mesh, RigidTransform::from_yaw(0.7, {0.05, -0.05, 0}), 2});
    scene.objects.push_back({&tree.mesh, RigidTransform::from_yaw(-1.2, {-0.1, 0.25, 0}), 3});
    scene.objects.push_back(
        {&pencil.mesh, RigidTransform::from_yaw(0.3, {0.15, 0.1, pencil.physics.rest_height}), 4});
    for (int i = 0; i < 10; ++i) {
      const double s = i / 9.0;
      const Vec3 p = {-0.45 + 0.4 * s, 0.0, 0.1 + 0.45 * std::sin(3.1 * s)};
      scene.objects.push_back({&links[i], RigidTransform::z_onto({1.0, 0.2, 1.0 - 2 * s}, p), 0});
    }
  }
};

void BM_Render4Views240x320(benchmark::State& state) {
  BenchScene b;
  Rasterizer raster({});
  std::vector<RenderedView> views(4, RenderedView(240, 320));
  for (auto _ : state) {
    for (int v = 0; v < 4; ++v)
      raster.render(b.scene, b.cams[v], Lighting{}, views[v].outputs(), v);
    benchmark::DoNotOptimize(views[3].rgb.data());
  }
  state.counters["views_per_s"] =
      benchmark::Counter(4.0, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["triangles"] = static_cast<double>(raster.last_stats().triangles_in);
}
BENCHMARK(BM_Render4Views240x320)->Unit(benchmark::kMillisecond);

void BM_Render4Views240x320DepthNoise(benchmark::State& state) {
  BenchScene b;
  RasterizerConfig cfg;
  cfg.depth_noise.enabled = true;
  cfg.depth_noise.dropout = 0.002f;
  Rasterizer raster(cfg);
  std::vector<RenderedView> views(4, RenderedView(240, 320));
  std::uint64_t frame = 0;
  for (auto _ : state) {
    for (int v = 0; v < 4; ++v)
      raster.render(b.scene, b.cams[v], Lighting{}, views[v].outputs(), frame * 4 + v);
    ++frame;
    benchmark::DoNotOptimize(views[3].depth_mm.data());
  }
  state.counters["views_per_s"] =
      benchmark::Counter(4.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Render4Views240x320DepthNoise)->Unit(benchmark::kMillisecond);

void BM_Render1View480x640(benchmark::State& state) {
  BenchScene b;
  CameraRigConfig full;
  full.resize_ratio = 1.0;
  const CameraModel cam = make_camera_rig(full)[0];
  RasterizerConfig cfg;
  cfg.height = 480;
  cfg.width = 640;
  Rasterizer raster(cfg);
  RenderedView view(480, 640);
  for (auto _ : state) {
    raster.render(b.scene, cam, Lighting{}, view.outputs());
    benchmark::DoNotOptimize(view.rgb.data());
  }
}
BENCHMARK(BM_Render1View480x640)->Unit(benchmark::kMillisecond);

// The twin-parts backbone on one rendered 240 x 320 view (24 x 32 x 384 output).
void BM_TwinPartsBackbone240x320(benchmark::State& state) {
  BenchScene b;
  Rasterizer raster({});
  RenderedView view(240, 320);
  raster.render(b.scene, b.cams[0], Lighting{}, view.outputs());
  gendp::sim::TwinPartsBackbone backbone;
  const auto s = backbone.shape();
  std::vector<float> grid(std::size_t(s.grid_h) * s.grid_w * s.dim);
  const gendp::BackboneInput in{{view.rgb.data(), 240, 320},
                                {view.part.data(), 240, 320},
                                {view.instance.data(), 240, 320},
                                0};
  for (auto _ : state) {
    const auto st = backbone.compute(in, {grid.data(), s.grid_h, s.grid_w, s.dim});
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(grid.data());
  }
}
BENCHMARK(BM_TwinPartsBackbone240x320)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
