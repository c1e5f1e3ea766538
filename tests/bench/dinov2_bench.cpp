// DINOv2 forward per view (core/dinov2_backbone.h) at GenDP's view: a 240×320 RGB image,
// 24×32 patches, 336×448 network input, random weights in the published safetensors layout.
//
//   Dinov2Gemm256         gemm() 256×256×256 on one thread (as gemm_bench's Gemm256/opt).
//   Dinov2/<model>/threads:<n>   compute() from the uint8 image (preprocessing included).
//     ms_per_view         wall clock per view
//     cpu_ms_per_view     process CPU time per view (all threads)
//     GFLOP/s             every GEMM's multiply-adds as 2 flops (patch embedding, qkv, q·k^T,
//                         P·v, projection, MLP) per wall second
//     GFLOP/s_per_core    the same per CPU second (what each busy thread achieves)
//     gemm_GFLOP/s        gemm 256³ measured on the calling thread just before every view
//                         (the machine is shared; this keeps the two under one load)
//     gemm_fraction       GFLOP/s_per_core / gemm_GFLOP/s
// Target (issue 4): ViT-S/14 gemm_fraction >= 0.6. Run: build/bench/dinov2_bench.
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/dinov2_backbone.h"
#include "core/dinov2_weights.h"
#include "kernels/gemm.h"
#include "kernels/simd.h"
#include "platform/thread_pool.h"

namespace {

using gendp::Dinov2Size;
using AlignedFloats = std::vector<float, xsimd::aligned_allocator<float, 64>>;

constexpr int kImageH = 240, kImageW = 320, kGridH = 24, kGridW = 32;

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double cpu_seconds(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// gemm() 256×256×256 on the calling thread, as gemm_bench's Gemm256/opt.
struct Gemm256 {
  static constexpr std::size_t n = 256;
  AlignedFloats a, b, c, scratch;
  gendp::kernels::GemmArgs g;
  Gemm256()
      : a(n * n, 0.5f),
        b(n * n, 0.25f),
        c(n * n),
        scratch(gendp::kernels::gemm_scratch_floats(n, n, n)) {
    g.m = g.n = g.k = n;
    g.a = a.data();
    g.lda = n;
    g.b = b.data();
    g.ldb = n;
    g.c = c.data();
    g.ldc = n;
  }
  // Runs `calls` GEMMs; returns their thread-CPU seconds.
  double run(int calls) {
    const double t0 = cpu_seconds(CLOCK_THREAD_CPUTIME_ID);
    for (int i = 0; i < calls; ++i) {
      gendp::kernels::gemm(g, scratch);
      benchmark::DoNotOptimize(c.data());
    }
    return cpu_seconds(CLOCK_THREAD_CPUTIME_ID) - t0;
  }
  static constexpr double flops = 2.0 * n * n * n;
};

void BM_Gemm256(benchmark::State& state) {
  Gemm256 g;
  double s = 0.0;
  for (auto _ : state) s += g.run(1);
  state.counters["GFLOP/s"] = Gemm256::flops * static_cast<double>(state.iterations()) / s / 1e9;
}
BENCHMARK(BM_Gemm256)->Name("Dinov2Gemm256");  // not "Gemm256/opt": gemm_bench owns that name

double dinov2_gflops(const gendp::Dinov2Arch& a, double gh, double gw) {
  const double D = a.dim, N = gh * gw, T = 1 + a.registers + N, P = a.patch, Hm = a.mlp_hidden;
  const double mlp = a.swiglu ? 2.0 * T * D * 2 * Hm + 2.0 * T * Hm * D : 4.0 * T * D * Hm;
  const double block = 2.0 * T * D * 3 * D + 4.0 * T * T * D + 2.0 * T * D * D + mlp;
  return (2.0 * N * 3 * P * P * D + a.depth * block) / 1e9;
}

// Uniform values, O(1) activations (the values do not change the speed; no denormals).
std::vector<std::byte> random_weight_file(const gendp::Dinov2Arch& arch,
                                          std::vector<std::vector<float>>& storage) {
  std::uint32_t s = 12345;
  auto next = [&s] {
    s ^= s << 13, s ^= s >> 17, s ^= s << 5;
    return static_cast<float>(s) * (1.0f / 4294967296.0f) * 2.0f - 1.0f;
  };
  std::vector<gendp::TensorToWrite> tensors;
  for (const auto& spec : gendp::dinov2_tensor_specs(arch)) {
    std::size_t n = 1;
    for (auto d : spec.shape) n *= static_cast<std::size_t>(d);
    const float scale = spec.shape.size() >= 2 && spec.shape.back() > 1
                            ? 1.0f / std::sqrt(static_cast<float>(n / spec.shape[0]))
                            : 0.5f;
    storage.emplace_back(n);
    for (auto& v : storage.back()) v = next() * scale;
    tensors.push_back({spec.name,
                       gendp::Dtype::kF32,
                       spec.shape,
                       {reinterpret_cast<const std::byte*>(storage.back().data()), n * 4}});
  }
  return gendp::serialize_safetensors("random.safetensors", tensors);
}

struct Model {
  std::string key;
  std::unique_ptr<gendp::ThreadPool> pool;
  std::unique_ptr<gendp::Dinov2Backbone> backbone;
};

// One model at a time (ViT-L's arena is 1.2 GB).
Model& model(Dinov2Size size, int threads) {
  static Model m;
  const std::string key = std::string(gendp::dinov2_size_name(size)) + std::to_string(threads);
  if (m.key != key) {
    m.backbone.reset();
    gendp::Dinov2Config cfg;
    cfg.size = size;
    cfg.threads = threads;
    std::vector<std::vector<float>> storage;
    const auto bytes = random_weight_file(cfg.arch(), storage);
    const auto file = gendp::SafetensorsFile::parse("random.safetensors", bytes);
    m.pool = std::make_unique<gendp::ThreadPool>(threads);
    m.backbone = std::make_unique<gendp::Dinov2Backbone>(
        cfg, gendp::BackboneShape{kImageH, kImageW, kGridH, kGridW, 0}, *m.pool, file);
    m.key = key;
  }
  return m;
}

void BM_Dinov2(benchmark::State& state, Dinov2Size size) {
  const int threads = static_cast<int>(state.range(0));
  Model& m = model(size, threads);
  std::vector<std::uint8_t> rgb(kImageH * kImageW * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>(i * 131 % 251);
  gendp::BackboneInput in;
  in.color = {rgb.data(), kImageH, kImageW};
  const auto shape = m.backbone->shape();
  std::vector<float> out(static_cast<std::size_t>(shape.grid_h) * shape.grid_w * shape.dim);
  const gendp::FeatureGridSpan span{out.data(), shape.grid_h, shape.grid_w, shape.dim};
  // The machine is shared: right before every view, ~20 ms of gemm 256³ on this thread
  // measure the GEMM throughput under the same conditions, and the model's rate is
  // compared with it in CPU time (descheduled time counts for neither).
  Gemm256 gemm;
  double wall = 0.0, cpu = 0.0, gemm_cpu = 0.0;
  int gemm_calls = 0;
  for (auto _ : state) {
    state.PauseTiming();
    gemm_cpu += gemm.run(12);
    gemm_calls += 12;
    state.ResumeTiming();
    const double w0 = wall_seconds(), c0 = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID);
    if (!m.backbone->compute(in, span).ok()) {
      state.SkipWithError("compute failed");
      break;
    }
    benchmark::DoNotOptimize(out.data());
    cpu += cpu_seconds(CLOCK_PROCESS_CPUTIME_ID) - c0;
    wall += wall_seconds() - w0;
  }
  const double iters = static_cast<double>(state.iterations());
  const double gf = dinov2_gflops(m.backbone->arch(), kGridH, kGridW);
  const double gemm_rate = Gemm256::flops * gemm_calls / gemm_cpu / 1e9;
  const double per_core = gf * iters / cpu;  // GFLOP per CPU-second, all threads
  state.counters["ms_per_view"] = wall / iters * 1e3;
  state.counters["cpu_ms_per_view"] = cpu / iters * 1e3;
  state.counters["GFLOP/s"] = gf * iters / wall;
  state.counters["GFLOP/s_per_core"] = per_core;
  state.counters["gemm_GFLOP/s"] = gemm_rate;
  state.counters["gemm_fraction"] = per_core / gemm_rate;
  state.counters["arena_MiB"] = static_cast<double>(m.backbone->plan().total_bytes()) / (1 << 20);
  state.SetLabel(m.backbone->name());
}

BENCHMARK_CAPTURE(BM_Dinov2, vits14, Dinov2Size::kSmall)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Dinov2, vitb14, Dinov2Size::kBase)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Dinov2, vitl14, Dinov2Size::kLarge)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
