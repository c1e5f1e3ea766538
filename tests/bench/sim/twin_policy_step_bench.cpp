// Speed of the twin per 10 Hz policy step, single thread: physics only (controller: 5 IK
// ticks + 25 Bullet steps at 250 Hz, oracle included) and physics + 4-view RGB-D rendering
// at 240 x 320 (the collect path: sim::OracleRollout). items_per_second = policy steps / s.
#include <benchmark/benchmark.h>

#include "sim_bullet/oracle_hang_mug.h"
#include "sim_bullet/oracle_insert_pencil.h"
#include "sim_bullet/oracle_rollout.h"

namespace gendp::sim {
namespace {

template <typename TaskT, typename OracleT>
void physics_steps(benchmark::State& state, const char* name) {
  auto task = make_task(name);
  std::uint64_t seed = 0;
  std::int64_t steps = 0;
  task->reset(seed);
  auto oracle = std::make_unique<OracleT>(static_cast<TaskT&>(*task), 0);
  for (auto _ : state) {
    if (task->done() || oracle->finished()) {
      state.PauseTiming();
      task->reset(++seed);
      oracle = std::make_unique<OracleT>(static_cast<TaskT&>(*task), static_cast<int>(seed));
      state.ResumeTiming();
    }
    task->step(oracle->next_action());
    ++steps;
  }
  state.SetItemsProcessed(steps);
}

void BM_HangMugPolicyStepPhysics(benchmark::State& state) {
  physics_steps<HangMugTask, HangMugOracle>(state, "hang_mug");
}
void BM_InsertPencilPolicyStepPhysics(benchmark::State& state) {
  physics_steps<InsertPencilTask, InsertPencilOracle>(state, "insert_pencil");
}

// Whole recorded episodes (physics + 4 views rendered every step); items = policy steps.
void rollout(benchmark::State& state, const char* name) {
  OracleRollout r(name, TaskConfig{});
  std::uint64_t seed = 0;
  std::int64_t steps = 0, episodes = 0;
  for (auto _ : state) {
    const RolloutResult res = r.run(seed++);
    steps += res.steps;
    ++episodes;
  }
  state.SetItemsProcessed(steps);
  state.counters["steps_per_episode"] = static_cast<double>(steps) / episodes;
}
void BM_HangMugEpisodeWithRendering(benchmark::State& state) {
  rollout(state, "hang_mug");
}
void BM_InsertPencilEpisodeWithRendering(benchmark::State& state) {
  rollout(state, "insert_pencil");
}

BENCHMARK(BM_HangMugPolicyStepPhysics)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_InsertPencilPolicyStepPhysics)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_HangMugEpisodeWithRendering)->Unit(benchmark::kSecond)->Iterations(3);
BENCHMARK(BM_InsertPencilEpisodeWithRendering)->Unit(benchmark::kSecond)->Iterations(3);

}  // namespace
}  // namespace gendp::sim

BENCHMARK_MAIN();
