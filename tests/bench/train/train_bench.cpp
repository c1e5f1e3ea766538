// Training throughput (issue 6), with the exact setup of `gendp train --config
// configs/hang_mug.yaml`: the task config's field pipeline, backbone (twin-parts, SIMULATED
// DINOv2 stand-in), policy (cpu preset sizes) and train settings, on oracle episodes the twin
// records in the set-up (seeds 0-2, train instances).
//   BM_FieldPrecompute  one episode's fields computed (no cache): seconds per episode.
//   BM_TrainStep        optimiser steps at the config's batch size, 1 and 2 libtorch threads:
//                       samples_per_s. summarize.py projects a full run from both.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "platform/episode_file.h"
#include "platform/heap_reuse.h"
#include "sim_bullet/oracle_rollout.h"
#include "support/task_config.h"
#include "train/episode_dataset.h"
#include "train/policy_trainer.h"
#include "train/train_config_yaml.h"

namespace gendp {
namespace {

namespace fs = std::filesystem;

fs::path repo_root() {
  return fs::path(__FILE__).parent_path().parent_path().parent_path().parent_path();
}

struct Setup {
  tools::TaskConfig task;
  train::TrainConfig train;
  fs::path dir;
  std::vector<std::string> files;
  double frames_per_episode = 0;

  Setup() {
    const fs::path root = repo_root();
    fs::current_path(root);  // the config's relative paths (urdf, refs)
    task = tools::load_task_config((root / "configs/hang_mug.yaml").string(), {});
    train = train::parse_train_config(task.root, task.source);
    dir = fs::temp_directory_path() / ("gendp_train_bench_" + std::to_string(::getpid()));
    fs::create_directories(dir / "data");
    sim::OracleRollout rollout("hang_mug", sim::TaskConfig{});
    int frames = 0;
    for (std::uint64_t seed = 0; files.size() < 3; ++seed) {
      auto r = rollout.run(seed);
      if (!r.success) continue;
      frames += r.steps;
      files.push_back(episode_path((dir / "data").string(), static_cast<std::int64_t>(seed)));
      write_episode(files.back(), r.episode);
    }
    frames_per_episode = static_cast<double>(frames) / static_cast<double>(files.size());
  }
  ~Setup() { fs::remove_all(dir); }

  train::DatasetSpec spec(const std::string& cache) const {
    train::DatasetSpec s;
    s.pipeline = task.field.pipeline;
    s.urdf_path = task.field.robot.urdf;
    s.reference_descriptors = task.refs;
    s.cache_dir = cache;
    s.backbone_key = task.backbone_key();
    const tools::TaskConfig* t = &task;
    s.make_backbone = [t]() { return t->make_backbone().backbone_owner(); };
    return s;
  }
};

Setup& setup() {
  static Setup s;  // one recording for all benchmarks of this binary
  return s;
}

void BM_FieldPrecompute(benchmark::State& state) {
  Setup& s = setup();
  std::size_t k = 0;
  double seconds = 0;
  std::int64_t episodes = 0, frames = 0;
  for (auto _ : state) {
    const std::vector<std::string> one{s.files[k++ % s.files.size()]};
    const auto t0 = std::chrono::steady_clock::now();
    train::DatasetReport r;
    auto eps = train::load_episode_tensors(one, s.spec(""), false, &r);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.SetIterationTime(dt);
    seconds += dt;
    frames += r.frames;
    ++episodes;
    benchmark::DoNotOptimize(eps.data());
  }
  state.counters["seconds_per_episode"] = seconds / static_cast<double>(episodes);
  state.counters["ms_per_frame"] = 1e3 * seconds / static_cast<double>(frames);
  state.counters["frames_per_episode"] = s.frames_per_episode;
  state.SetLabel("backbone " + s.task.backbone_label());
}

void BM_TrainStep(benchmark::State& state) {
  Setup& s = setup();
  keep_freed_memory_in_heap();  // as gendp train does
  train::DatasetReport r;
  const auto eps = train::load_episode_tensors(s.files, s.spec(""), false, &r);
  train::TrainConfig tc = s.train;
  tc.threads = static_cast<int>(state.range(0));
  const std::int64_t warm = 2, timed = 6;
  tc.steps = warm + timed;
  tc.val_every = 1 << 30;
  tc.checkpoint_every = 1 << 30;
  tc.log_every = 1;
  const fs::path ckpt = s.dir / "ckpt";
  double seconds = 0;
  std::int64_t samples = 0;
  for (auto _ : state) {
    train::PolicyTrainer trainer(s.task.policy, tc, eps, {});
    std::chrono::steady_clock::time_point t0;
    trainer.run(ckpt.string(), nullptr, [&](const train::TrainProgress& p) {
      if (p.step == warm) t0 = std::chrono::steady_clock::now();
    });
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fs::remove_all(ckpt);
    state.SetIterationTime(dt / static_cast<double>(timed));  // per optimiser step
    seconds += dt;
    samples += timed * tc.batch_size;
  }
  state.counters["samples_per_s"] = static_cast<double>(samples) / seconds;
  state.counters["batch_size"] = tc.batch_size;
  state.counters["config_steps"] = static_cast<double>(s.train.steps);
  state.counters["episodes_full_run"] = 200;  // Hang Mug demonstrations (spec §7)
}

BENCHMARK(BM_FieldPrecompute)->Unit(benchmark::kSecond)->UseManualTime()->Iterations(3);
BENCHMARK(BM_TrainStep)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(1);

}  // namespace
}  // namespace gendp

BENCHMARK_MAIN();
