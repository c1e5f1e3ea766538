// The full policy step (encoder × n_obs_steps frames + K denoising steps + decoding) for the
// cpu and paper presets, K in {10, 16, 100} (DDIM for 10 and 16, the authors' DDPM for 100),
// on 1 and 2 threads (platform ThreadPool). Each repetition is ONE step (Iterations(1)), so
// the custom statistics p50 / p99 are percentiles of single-step wall times. Counters:
//   GFLOP       multiply-add FLOPs of one step (convs, GEMMs, linears; PolicyModel::step_flops)
//   GFLOP/s     achieved
//   gemm_frac   achieved / (threads × the single-thread GEMM throughput measured in this
//               process on a 256³ packed gemm(), the best of 5 runs of ~50 ms)
// Target (issue 5): cpu, DDIM-16, 2 threads: p50 <= 15 ms, p99 <= 1.2 × p50.
// Weights are random (PyTorch-like scales): speed does not depend on their values.
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/policy.h"
#include "kernels/gemm.h"
#include "platform/thread_pool.h"
#include "tests/support/policy_test_data.h"

namespace {

using namespace gendp;

double thread_cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double measured_gemm_gflops() {
  static const double best = [] {
    const std::size_t n = 256;
    std::vector<float> a(n * n, 0.5f), b(n * n, 0.25f), c(n * n),
        scratch(kernels::gemm_scratch_floats(n, n, n));
    kernels::GemmArgs g{.m = n,
                        .n = n,
                        .k = n,
                        .a = a.data(),
                        .lda = n,
                        .b = b.data(),
                        .ldb = n,
                        .c = c.data(),
                        .ldc = n};
    double top = 0;
    for (int rep = 0; rep < 5; ++rep) {
      const double t0 = thread_cpu_seconds();
      int calls = 0;
      double s = 0;
      while ((s = thread_cpu_seconds() - t0) < 0.05) {
        kernels::gemm(g, scratch);
        benchmark::DoNotOptimize(c.data());
        ++calls;
      }
      top = std::max(top, 2.0 * n * n * n * calls / s / 1e9);
    }
    return top;
  }();
  return best;
}

// Model, data and thread pool live across repetitions, as in a control loop (a pool made
// per repetition would time thread start-up and the first wake-up of a fresh worker).
struct Rig {
  std::unique_ptr<PolicyModel> model;
  std::unique_ptr<PolicyData> data;
  std::unique_ptr<ThreadPool> pool;
  std::vector<std::vector<float>> frames;
};

// One model per (preset, sampler, K, threads); the random weights are made once per preset.
Rig& rig(const std::string& preset, int steps, int threads) {
  static std::map<std::string, std::map<std::string, std::vector<float>>> weights;
  static std::map<std::string, std::unique_ptr<Rig>> rigs;
  const std::string key = preset + "/" + std::to_string(steps) + "/" + std::to_string(threads);
  auto it = rigs.find(key);
  if (it != rigs.end()) return *it->second;
  PolicyConfig c = preset == "paper" ? PolicyConfig::paper() : PolicyConfig::cpu();
  c.diffusion.sampler = steps == 100 ? SamplerKind::kDdpm : SamplerKind::kDdim;
  c.diffusion.num_inference_steps = steps;
  c.threads = threads;
  auto& w = weights[preset];
  if (w.empty()) w = test::random_policy_tensors(c, 5);
  auto r = std::make_unique<Rig>();
  r->model = std::make_unique<PolicyModel>(
      c, PolicyWeights::from_tensors(c, test::test_action_normalizer(c), w));
  r->data = std::make_unique<PolicyData>(*r->model);
  r->pool = std::make_unique<ThreadPool>(threads);
  for (int f = 0; f < c.n_obs_steps; ++f) r->frames.push_back(test::random_field(c, 30 + f));
  return *rigs.emplace(key, std::move(r)).first->second;
}

void BM_PolicyStep(benchmark::State& state, std::string preset, int steps, int threads) {
  Rig& r = rig(preset, steps, threads);
  ThreadPool& pool = *r.pool;
  std::vector<const float*> frames;
  for (const auto& f : r.frames) frames.push_back(f.data());
  std::uint64_t seed = 0;
  bool ok = true;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    ok &= policy_step(*r.model, *r.data, frames, seed++, pool).ok();
    benchmark::DoNotOptimize(r.data->chunk().data());
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!ok) state.SkipWithError("policy step failed");
  const double flops = r.model->step_flops();
  state.counters["gemm_frac"] = flops * static_cast<double>(state.iterations()) / wall / 1e9 /
                                (threads * measured_gemm_gflops());
  state.counters["GFLOP"] = flops / 1e9;
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["gemm_GFLOP/s_1t"] = measured_gemm_gflops();
  state.SetLabel(std::string(sampler_name(r.model->config().diffusion.sampler)) + "-" +
                 std::to_string(steps) + " threads " + std::to_string(threads));
}

double percentile(const std::vector<double>& v, double q) {
  std::vector<double> s(v);
  std::sort(s.begin(), s.end());
  if (s.empty()) return 0;
  // Nearest-rank percentile.
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(s.size())));
  return s[std::min(s.size() - 1, rank == 0 ? 0 : rank - 1)];
}

void register_all() {
  for (const std::string preset : {"cpu", "paper"}) {
    for (int steps : {10, 16, 100}) {
      for (int threads : {1, 2}) {
        const std::string name = "BM_PolicyStep/" + preset + "/" +
                                 (steps == 100 ? "ddpm" : "ddim") + std::to_string(steps) +
                                 "/threads:" + std::to_string(threads);
        // Single steps as repetitions: 1000 on the cpu preset's DDIM rows, so p99 is the 990th
        // of 1000 sorted steps rather than the 2nd-worst of 100; fewer where a step takes seconds.
        const int reps = preset == "cpu" ? (steps == 100 ? 30 : 1000) : (steps == 100 ? 3 : 10);
        benchmark::RegisterBenchmark(name.c_str(), BM_PolicyStep, preset, steps, threads)
            ->Iterations(1)
            ->Repetitions(reps)
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond)
            ->ComputeStatistics("p50",
                                [](const std::vector<double>& v) { return percentile(v, 0.5); })
            ->ComputeStatistics("p99",
                                [](const std::vector<double>& v) { return percentile(v, 0.99); });
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
