// The whole semantic field step (spec §1), single thread, excluding the backbone: 4 views x
// 240 x 320, D = 384 and 1024 on a 24 x 32 grid, N = 1000 / 100 (pencil, S = 1) and
// N = 4000 / 400 (hang mug, S = 3). Targets: p50 <= 10 ms (N = 1000) and <= 25 ms
// (N = 4000). Per-stage times are reported as counters (thread CPU ms per step, mean over the run).
#include <benchmark/benchmark.h>

#include <time.h>

#include <chrono>
#include <vector>

#include "core/semantic_field.h"
#include "tests/support/field_bench_scene.h"

namespace {
using namespace gendp;

// Thread CPU time per stage (the development machine is shared, so wall time per stage
// would include other processes' time slices).
class StageClock final : public FieldStageObserver {
 public:
  void start() { last_ = now_ms(); }
  void stage_done(FieldStage s) override {
    const double now = now_ms();
    total_[static_cast<int>(s)] += now - last_;
    last_ = now;
  }
  double total(int s) const { return total_[s]; }

 private:
  static double now_ms() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
  }
  double last_ = 0;
  double total_[kFieldStageCount] = {};
};

void BM_SemanticField(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), g = static_cast<int>(state.range(1));
  const int sem = static_cast<int>(state.range(2)), dim = static_cast<int>(state.range(3));
  const test::FieldScene scene = test::bench_scene();
  const SemanticFieldConfig config = test::bench_config(scene, n, g, sem, dim);
  test::SceneFrame frame(scene, 24, 32, dim, test::random_labels(dim, 3));
  test::make_bench_frame(scene, config, 1, &frame);
  std::vector<float> refs(static_cast<std::size_t>(sem) * dim);
  const auto labels = test::random_labels(dim, 3);
  for (int s = 0; s < sem; ++s)
    for (int k = 0; k < dim; ++k) refs[s * dim + k] = labels[s][k];
  SemanticField field(config, refs);
  StageClock clock;
  field.set_stage_observer(&clock);
  const FieldFrame ff = frame.frame();
  for (auto _ : state) {
    clock.start();
    const StepStatus st = field.step(ff);
    if (!st.ok()) state.SkipWithError(st.detail);
    benchmark::DoNotOptimize(field.output().data());
  }
  for (int s = 0; s < kFieldStageCount; ++s) {
    state.counters[std::string("cpu_ms_") + field_stage_name(static_cast<FieldStage>(s))] =
        clock.total(s) / static_cast<double>(state.iterations());
  }
  const SemanticFieldStats& st = field.stats();
  state.counters["backprojected"] = static_cast<double>(st.backprojected);
  state.counters["voxels"] = static_cast<double>(st.voxels);
  state.counters["after_robot"] = static_cast<double>(st.after_robot);
  state.counters["candidates"] = static_cast<double>(st.candidates);
  state.counters["surface"] = static_cast<double>(st.surface);
  state.counters["arena_MiB"] = static_cast<double>(field.arena_bytes()) / (1 << 20);
}

BENCHMARK(BM_SemanticField)
    ->ArgNames({"N", "G", "S", "D"})
    ->Args({1000, 100, 1, 384})
    ->Args({1000, 100, 1, 1024})
    ->Args({4000, 400, 3, 384})
    ->Args({4000, 400, 3, 1024})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
