// Single-core FP32 peak and GEMM throughput (run single-threaded: `make bench`).
//
//   BM_FmaPeak      independent xsimd FMA chains, enough to cover the FMA latency on every
//                   FMA pipe: the measured peak (GFLOP/s counter).
//   BM_Gemm/256     gemm() 256×256×256, packed path; counters GFLOP/s and peak_fraction
//                   (against the peak measured in this process, same method as BM_FmaPeak).
//   BM_GemmRef/256  gemm_ref(), the triple loop.
//   BM_Gemm*Shape   the runtime's other GEMM shapes (conv im2col, Linear on one row, ...).
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <random>
#include <vector>

#include "kernels/gemm.h"
#include "kernels/simd.h"

namespace {

using gendp::kernels::FloatBatch;
using gendp::kernels::GemmArgs;
using gendp::kernels::kFloatLanes;
using AlignedFloats = std::vector<float, xsimd::aligned_allocator<float, 64>>;

// 12 independent chains: latency 4 × 2 FMA pipes needs >= 8 in flight; 12 measured best
// on this machine (8: ~85 %, 16/24: equal or a little lower).
constexpr int kChains = 12;
constexpr long kFmaStepsPerCall = 1 << 16;

__attribute__((noinline)) float fma_chains(long steps, float seed) {
  FloatBatch acc[kChains];
  for (int i = 0; i < kChains; ++i) acc[i] = FloatBatch(seed + static_cast<float>(i));
  const FloatBatch m(0.999f), a(0.001f);
  for (long s = 0; s < steps; ++s) {
#pragma GCC unroll 16
    for (int i = 0; i < kChains; ++i) acc[i] = xsimd::fma(acc[i], m, a);
  }
  FloatBatch sum(0.0f);
  for (int i = 0; i < kChains; ++i) sum += acc[i];
  return xsimd::hadd(sum);
}

constexpr double kFmaFlopsPerCall = 2.0 * kChains * kFloatLanes * kFmaStepsPerCall;

// This thread's CPU time in seconds: the machine may be shared, and CPU time (what Google
// Benchmark's rate counters use too) does not count time spent descheduled.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The seed goes through DoNotOptimize so the (pure) call cannot be hoisted or folded.
float opaque_fma_chains() {
  float seed = 1.0f;
  benchmark::DoNotOptimize(seed);
  return fma_chains(kFmaStepsPerCall, seed);
}

// Best of 5 timed runs of ~50 ms CPU each, in GFLOP/s; computed once per process.
double measured_peak_gflops() {
  static const double peak = [] {
    double best = 0.0;
    for (int rep = 0; rep < 5; ++rep) {
      const double t0 = thread_cpu_seconds();
      int calls = 0;
      double s = 0.0;
      while ((s = thread_cpu_seconds() - t0) < 0.05) {
        benchmark::DoNotOptimize(opaque_fma_chains());
        ++calls;
      }
      best = std::max(best, kFmaFlopsPerCall * calls / s / 1e9);
    }
    return best;
  }();
  return peak;
}

void BM_FmaPeak(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(opaque_fma_chains());
  state.counters["GFLOP/s"] =
      benchmark::Counter(kFmaFlopsPerCall / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(gendp::kernels::simd_arch_name());
}
BENCHMARK(BM_FmaPeak);

struct GemmCase {
  AlignedFloats a, b, c, scratch;
  GemmArgs args;
  GemmCase(std::size_t m, std::size_t n, std::size_t k, bool ta, bool tb) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
    a.resize(m * k);
    b.resize(k * n);
    c.resize(m * n);
    for (auto& v : a) v = dist(rng);
    for (auto& v : b) v = dist(rng);
    scratch.resize(gendp::kernels::gemm_scratch_floats(m, n, k));
    args = {.m = m,
            .n = n,
            .k = k,
            .a = a.data(),
            .lda = ta ? m : k,
            .trans_a = ta,
            .b = b.data(),
            .ldb = tb ? k : n,
            .trans_b = tb,
            .c = c.data(),
            .ldc = n};
  }
  double flops() const { return 2.0 * args.m * args.n * args.k; }
};

// Runs gemm (or gemm_ref) and reports GFLOP/s plus the fraction of the measured peak.
void run_gemm(benchmark::State& state, std::size_t m, std::size_t n, std::size_t k, bool ta,
              bool tb, bool reference) {
  GemmCase g(m, n, k, ta, tb);
  const double peak = measured_peak_gflops();
  const double t0 = thread_cpu_seconds();
  for (auto _ : state) {
    if (reference) {
      gendp::kernels::gemm_ref(g.args);
    } else {
      gendp::kernels::gemm(g.args, g.scratch);
    }
    benchmark::DoNotOptimize(g.c.data());
    benchmark::ClobberMemory();
  }
  const double s = thread_cpu_seconds() - t0;
  const double gflops = g.flops() * static_cast<double>(state.iterations()) / s / 1e9;
  state.counters["GFLOP/s"] =
      benchmark::Counter(g.flops() / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["peak_fraction"] = gflops / peak;
  state.counters["peak_GFLOP/s"] = peak;
}

void BM_Gemm(benchmark::State& state) {
  constexpr std::size_t n = 256;
  run_gemm(state, n, n, n, false, false, false);
}
BENCHMARK(BM_Gemm)->Name("Gemm256/opt");

void BM_GemmRef(benchmark::State& state) {
  constexpr std::size_t n = 256;
  run_gemm(state, n, n, n, false, false, true);
}
BENCHMARK(BM_GemmRef)->Name("Gemm256/ref");

// Runtime shapes: conv1d C=256 L=16 K=5 (dot path), conv-transpose C=256 L=8 (A in place),
// Linear 1×256 -> 1024 (dot strip), ViT qkv 257×384 -> 1152 (packed, transposed B).
void BM_GemmConvShape(benchmark::State& state) {
  run_gemm(state, 256, 16, 1280, false, true, false);
}
BENCHMARK(BM_GemmConvShape);
void BM_GemmConvTransposeShape(benchmark::State& state) {
  run_gemm(state, 1024, 8, 256, true, false, false);
}
BENCHMARK(BM_GemmConvTransposeShape);
void BM_GemmLinearOneRow(benchmark::State& state) {
  run_gemm(state, 1, 1024, 256, false, true, false);
}
BENCHMARK(BM_GemmLinearOneRow);
void BM_GemmVitQkv(benchmark::State& state) {
  run_gemm(state, 257, 1152, 384, false, true, false);
}
BENCHMARK(BM_GemmVitQkv);

}  // namespace

BENCHMARK_MAIN();
