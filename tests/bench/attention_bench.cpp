// Multi-head self-attention of a DINOv2 ViT-S/14 block (D = 384, H = 6, d = 64), optimised vs
// reference, single thread:
//   Attention769x384h6: a 24×32 patch grid + CLS (336×448 input), T = 769 tokens
//   Attention197x384h6: a 14×14 patch grid + CLS (196×196 input), T = 197 tokens
// GFLOP/s counts the multiply-adds as 2 flops: 8·T·D² (qkv and projection) + 4·T²·D (the
// per-head scores and P·v products); softmax and scaling are not counted.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "kernels/attention.h"
#include "kernels/simd.h"

namespace {

namespace k = gendp::kernels;
using AlignedFloats = std::vector<float, xsimd::aligned_allocator<float, 64>>;

AlignedFloats random_floats(std::size_t n, float scale) {
  std::mt19937 rng(static_cast<unsigned>(n));
  std::uniform_real_distribution<float> dist(-scale, scale);
  AlignedFloats v(n);
  for (auto& x : v) x = dist(rng);
  return v;
}

template <std::size_t T, bool Ref>
void BM_Attention(benchmark::State& state) {
  const k::AttentionShape s{T, 384, 6};
  const std::size_t D = s.dim;
  const float g = 3.0f / std::sqrt(static_cast<float>(D));  // O(1) q, k, v and scores
  const auto x = random_floats(T * D, 1.0f), w_qkv = random_floats(3 * D * D, g),
             b_qkv = random_floats(3 * D, 1.0f), w_proj = random_floats(D * D, g),
             b_proj = random_floats(D, 1.0f);
  AlignedFloats y(T * D);
  AlignedFloats scratch(Ref ? k::attention_ref_scratch_floats(s) : k::attention_scratch_floats(s));
  for (auto _ : state) {
    const bool ok = Ref ? k::attention_ref(s, x.data(), w_qkv.data(), b_qkv.data(), w_proj.data(),
                                           b_proj.data(), y.data(), scratch)
                        : k::attention(s, x.data(), w_qkv.data(), b_qkv.data(), w_proj.data(),
                                       b_proj.data(), y.data(), scratch);
    if (!ok) {
      state.SkipWithError("attention returned false");
      break;
    }
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  const double t = static_cast<double>(T), d = static_cast<double>(D);
  const double flops = 8.0 * t * d * d + 4.0 * t * t * d;
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["scratch_MiB"] = static_cast<double>(scratch.size() * sizeof(float)) / (1 << 20);
}

BENCHMARK(BM_Attention<769, true>)->Name("Attention769x384h6/ref")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Attention<769, false>)->Name("Attention769x384h6/opt")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Attention<197, true>)->Name("Attention197x384h6/ref")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Attention<197, false>)->Name("Attention197x384h6/opt")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
