// The neural-op kernels, optimised vs reference, at the runtime's sizes (Diffusion Policy
// ConditionalUnet1D at horizon 16 with 256/512 channels, DINOv2-S at 257 tokens × 384).
// Each benchmark is registered twice, `/opt` and `/ref`; run single-threaded.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "kernels/activations.h"
#include "kernels/conv1d.h"
#include "kernels/conv_transpose1d.h"
#include "kernels/group_max.h"
#include "kernels/linear.h"
#include "kernels/norm.h"
#include "kernels/simd.h"
#include "kernels/sinusoidal_embedding.h"

namespace {

namespace k = gendp::kernels;
using AlignedFloats = std::vector<float, xsimd::aligned_allocator<float, 64>>;

AlignedFloats random_floats(std::size_t n, float lo = -1.0f, float hi = 1.0f) {
  static std::mt19937 rng(7);
  std::uniform_real_distribution<float> dist(lo, hi);
  AlignedFloats v(n);
  for (auto& x : v) x = dist(rng);
  return v;
}

void conv1d_case(benchmark::State& state, const k::Conv1dShape& s, bool ref) {
  const auto x = random_floats(s.in_channels * s.length);
  const auto w = random_floats(s.out_channels * s.in_channels * s.kernel);
  const auto b = random_floats(s.out_channels);
  AlignedFloats y(s.out_channels * k::conv1d_out_length(s));
  AlignedFloats scratch(k::conv1d_scratch_floats(s));
  for (auto _ : state) {
    if (ref) {
      k::conv1d_ref(s, x.data(), w.data(), b.data(), y.data());
    } else {
      k::conv1d(s, x.data(), w.data(), b.data(), y.data(), scratch);
    }
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  const double flops = 2.0 * s.out_channels * k::conv1d_out_length(s) * s.in_channels * s.kernel;
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Conv1dSame_C256_L16_K5(benchmark::State& st, bool ref) {
  conv1d_case(st, k::conv1d_same_shape(256, 256, 16, 5), ref);
}
BENCHMARK_CAPTURE(BM_Conv1dSame_C256_L16_K5, opt, false);
BENCHMARK_CAPTURE(BM_Conv1dSame_C256_L16_K5, ref, true);

void BM_Conv1dSame_C512_L8_K5(benchmark::State& st, bool ref) {
  conv1d_case(st, k::conv1d_same_shape(512, 512, 8, 5), ref);
}
BENCHMARK_CAPTURE(BM_Conv1dSame_C512_L8_K5, opt, false);
BENCHMARK_CAPTURE(BM_Conv1dSame_C512_L8_K5, ref, true);

void BM_Conv1dDownsample_C256_L16(benchmark::State& st, bool ref) {
  conv1d_case(st, k::conv1d_downsample_shape(256, 16), ref);
}
BENCHMARK_CAPTURE(BM_Conv1dDownsample_C256_L16, opt, false);
BENCHMARK_CAPTURE(BM_Conv1dDownsample_C256_L16, ref, true);

void BM_Conv1x1_C256to512_L16(benchmark::State& st, bool ref) {
  conv1d_case(st, k::conv1x1_shape(256, 512, 16), ref);
}
BENCHMARK_CAPTURE(BM_Conv1x1_C256to512_L16, opt, false);
BENCHMARK_CAPTURE(BM_Conv1x1_C256to512_L16, ref, true);

void BM_ConvTranspose1dUpsample_C256_L8(benchmark::State& state, bool ref) {
  const auto s = k::conv_transpose1d_upsample_shape(256, 8);
  const auto x = random_floats(s.in_channels * s.length);
  const auto w = random_floats(s.in_channels * s.out_channels * s.kernel);
  const auto b = random_floats(s.out_channels);
  AlignedFloats y(s.out_channels * k::conv_transpose1d_out_length(s));
  AlignedFloats scratch(k::conv_transpose1d_scratch_floats(s));
  for (auto _ : state) {
    if (ref) {
      k::conv_transpose1d_ref(s, x.data(), w.data(), b.data(), y.data());
    } else {
      k::conv_transpose1d(s, x.data(), w.data(), b.data(), y.data(), scratch);
    }
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  const double flops = 2.0 * s.in_channels * s.out_channels * s.kernel * s.length;
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_CAPTURE(BM_ConvTranspose1dUpsample_C256_L8, opt, false);
BENCHMARK_CAPTURE(BM_ConvTranspose1dUpsample_C256_L8, ref, true);

void BM_GroupNorm_G8_C256_L16(benchmark::State& state, bool ref) {
  const auto x = random_floats(256 * 16, -2.0f, 3.0f);
  const auto g = random_floats(256), b = random_floats(256);
  AlignedFloats y(256 * 16);
  for (auto _ : state) {
    (ref ? k::group_norm_ref : k::group_norm)(8, 256, 16, x.data(), g.data(), b.data(), y.data(),
                                              k::kGroupNormEps);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK_CAPTURE(BM_GroupNorm_G8_C256_L16, opt, false);
BENCHMARK_CAPTURE(BM_GroupNorm_G8_C256_L16, ref, true);

void BM_LayerNorm_T257_D384(benchmark::State& state, bool ref) {
  const auto x = random_floats(257 * 384, -2.0f, 3.0f);
  const auto g = random_floats(384), b = random_floats(384);
  AlignedFloats y(257 * 384);
  for (auto _ : state) {
    (ref ? k::layer_norm_ref : k::layer_norm)(257, 384, x.data(), g.data(), b.data(), y.data(),
                                              1e-6f);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK_CAPTURE(BM_LayerNorm_T257_D384, opt, false);
BENCHMARK_CAPTURE(BM_LayerNorm_T257_D384, ref, true);

void elementwise_case(benchmark::State& state, void (*fn)(const float*, float*, std::size_t),
                      std::size_t n) {
  const auto x = random_floats(n, -6.0f, 6.0f);
  AlignedFloats y(n);
  for (auto _ : state) {
    fn(x.data(), y.data(), n);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}

// Mish on a (256, 16) UNet activation; GELU on the DINOv2-S MLP hidden (257 × 1536).
void BM_Mish_4096(benchmark::State& st, bool ref) {
  elementwise_case(st, ref ? k::mish_ref : k::mish, 4096);
}
BENCHMARK_CAPTURE(BM_Mish_4096, opt, false);
BENCHMARK_CAPTURE(BM_Mish_4096, ref, true);
void BM_Gelu_257x1536(benchmark::State& st, bool ref) {
  elementwise_case(st, ref ? k::gelu_ref : k::gelu, 257 * 1536);
}
BENCHMARK_CAPTURE(BM_Gelu_257x1536, opt, false);
BENCHMARK_CAPTURE(BM_Gelu_257x1536, ref, true);
void BM_Relu_4096(benchmark::State& st, bool ref) {
  elementwise_case(st, ref ? k::relu_ref : k::relu, 4096);
}
BENCHMARK_CAPTURE(BM_Relu_4096, opt, false);
BENCHMARK_CAPTURE(BM_Relu_4096, ref, true);

// Attention probabilities of DINOv2-S: 6 heads × 257 query rows × 257 keys.
void BM_Softmax_1542x257(benchmark::State& state, bool ref) {
  const std::size_t rows = 6 * 257, cols = 257;
  const auto x = random_floats(rows * cols, -8.0f, 8.0f);
  AlignedFloats y(rows * cols);
  for (auto _ : state) {
    (ref ? k::softmax_rows_ref : k::softmax_rows)(rows, cols, x.data(), y.data());
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK_CAPTURE(BM_Softmax_1542x257, opt, false);
BENCHMARK_CAPTURE(BM_Softmax_1542x257, ref, true);

void linear_case(benchmark::State& state, std::size_t rows, std::size_t in, std::size_t out,
                 bool ref) {
  const auto x = random_floats(rows * in), w = random_floats(out * in), b = random_floats(out);
  AlignedFloats y(rows * out), scratch(k::linear_scratch_floats(rows, in, out));
  for (auto _ : state) {
    if (ref) {
      k::linear_ref(rows, in, out, x.data(), w.data(), b.data(), y.data());
    } else {
      k::linear(rows, in, out, x.data(), w.data(), b.data(), y.data(), scratch);
    }
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * rows * in * out / 1e9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
}
void BM_Linear_1x256to1024(benchmark::State& st, bool ref) {
  linear_case(st, 1, 256, 1024, ref);
}
BENCHMARK_CAPTURE(BM_Linear_1x256to1024, opt, false);
BENCHMARK_CAPTURE(BM_Linear_1x256to1024, ref, true);
void BM_Linear_257x384to1152(benchmark::State& st, bool ref) {
  linear_case(st, 257, 384, 1152, ref);
}
BENCHMARK_CAPTURE(BM_Linear_257x384to1152, opt, false);
BENCHMARK_CAPTURE(BM_Linear_257x384to1152, ref, true);

// PointNet++ set abstraction: 128 channels, 512 centroids, 32 neighbours.
void BM_GroupMax_C128_G512_S32(benchmark::State& state, bool ref) {
  const auto x = random_floats(128 * 512 * 32);
  AlignedFloats out(128 * 512);
  for (auto _ : state) {
    (ref ? k::group_max_ref : k::group_max)(128, 512, 32, x.data(), out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK_CAPTURE(BM_GroupMax_C128_G512_S32, opt, false);
BENCHMARK_CAPTURE(BM_GroupMax_C128_G512_S32, ref, true);

void BM_SinusoidalEmbedding_Dim256(benchmark::State& state, bool ref) {
  const float t = 42.0f;
  AlignedFloats out(256);
  for (auto _ : state) {
    (ref ? k::sinusoidal_embedding_ref : k::sinusoidal_embedding)(&t, 1, 256, out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK_CAPTURE(BM_SinusoidalEmbedding_Dim256, opt, false);
BENCHMARK_CAPTURE(BM_SinusoidalEmbedding_Dim256, ref, true);

}  // namespace

BENCHMARK_MAIN();
