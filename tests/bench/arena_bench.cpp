// Memory the field front end's kernels need per configuration, from the arena planner
// (recorded as counters so `make bench` keeps them in results/bench/), and the cost of
// planning. The buffers follow spec §1 steps 4-8 with the kernels' own scratch sizes; the
// semantic-field issue replaces this with the builder's real plan.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "core/arena.h"
#include "kernels/ball_query.h"
#include "kernels/farthest_point_sampling.h"
#include "kernels/voxel_grid.h"

namespace {
using namespace gendp;

struct FrontEnd {
  int views, width, height, n_total, n_gripper, feature_dim, feature_h, feature_w;
};

ArenaPlan plan_front_end(const FrontEnd& c) {
  ArenaPlan plan;
  const std::int64_t pixels = static_cast<std::int64_t>(c.width) * c.height;
  const std::int64_t fused = pixels * c.views;  // worst case: every pixel valid
  const std::int64_t n_obj = c.n_total - c.n_gripper;
  // Persistent: per-view fixed-point ray tables and the output cloud.
  plan.persistent_array<std::int32_t>("ray_tables", 3 * (c.width + c.height) * c.views);
  plan.persistent_array<float>("field_out", static_cast<std::int64_t>(c.n_total) * (3 + 3));
  // op 0: back-projection of one view at a time; op 1: fused cloud appended.
  plan.scratch_array<float>("view_xyz", 3 * pixels, 0, 1);
  plan.scratch_array<std::uint8_t>("view_valid", pixels, 0, 1);
  plan.scratch_array<float>("fused_xyz", 3 * fused, 1, 2);
  // op 2: voxel downsample; op 3: surface filter over the voxels.
  plan.scratch_array<std::uint32_t>("voxel_scratch", kernels::voxel_downsample_scratch_u32(fused),
                                    2, 2);
  plan.scratch_array<float>("voxel_xyz", 3 * fused, 2, 4);
  // op 4: FPS to the object points.
  plan.scratch("fps_scratch", kernels::fps_scratch_bytes(fused), 4, 4);
  plan.scratch_array<std::int32_t>("fps_idx", n_obj, 4, 5);
  // op 5: field evaluation: per view u, v, z, d and the sampled features.
  plan.scratch_array<float>("projected", 4 * static_cast<std::int64_t>(c.n_total), 5, 5);
  plan.scratch_array<float>("sampled", static_cast<std::int64_t>(c.n_total) * c.feature_dim, 5, 6);
  plan.scratch_array<float>("fused_features", static_cast<std::int64_t>(c.n_total) * c.feature_dim,
                            5, 7);
  plan.freeze();
  return plan;
}

void BM_PlanFrontEnd(benchmark::State& state, FrontEnd c) {
  std::size_t total = 0;
  for (auto _ : state) {
    ArenaPlan plan = plan_front_end(c);
    total = plan.total_bytes();
    benchmark::DoNotOptimize(total);
  }
  const ArenaPlan plan = plan_front_end(c);
  state.counters["persistent_bytes"] = static_cast<double>(plan.persistent_bytes());
  state.counters["scratch_high_water_bytes"] = static_cast<double>(plan.scratch_high_water());
  state.counters["scratch_unshared_bytes"] = static_cast<double>(plan.scratch_unshared_bytes());
  state.counters["total_bytes"] = static_cast<double>(plan.total_bytes());
}
// Hang mug (N 4000 / 400 gripper, DINOv2 ViT-L 1024-D) and pencil (1000 / 100), 4 views.
BENCHMARK_CAPTURE(BM_PlanFrontEnd, hang_mug_vitl, FrontEnd{4, 320, 240, 4000, 400, 1024, 24, 32})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PlanFrontEnd, pencil_vitl, FrontEnd{4, 320, 240, 1000, 100, 1024, 24, 32})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PlanFrontEnd, hang_mug_vits, FrontEnd{4, 320, 240, 4000, 400, 384, 24, 32})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
