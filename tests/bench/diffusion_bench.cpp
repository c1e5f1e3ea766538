// Denoising-step kernels (spec §5: 100-step cosine DDPM, DDIM 10-16 steps) at the policy's
// action size n = 16 (horizon) x 10 (action dims) x 2 (arms) = 320 and at n = 4096,
// scalar reference vs SIMD, single thread; plus the Philox normals that feed DDPM's noise.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "kernels/ddim_step.h"
#include "kernels/ddpm_step.h"
#include "kernels/diffusion_schedule.h"
#include "kernels/philox.h"

namespace {
using namespace gendp::kernels;

constexpr int kT = 100;

std::vector<double> cosine_alphas_cumprod() {
  std::vector<double> b(kT), a(kT), c(kT);
  if (!make_schedule({}, b, a, c)) std::abort();
  return c;
}

struct Inputs {
  explicit Inputs(std::size_t n) : eps(n), x(n), z(n), out(n) {
    philox_normal(1, 0, 0, eps);
    philox_normal(1, 1, 0, x);
    philox_normal(1, 2, 0, z);
  }
  std::vector<float> eps, x, z, out;
};

template <bool kSimd>
void BM_DdpmStep(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto ab = cosine_alphas_cumprod();
  DdpmStepPlan plan;
  if (!make_ddpm_step_plan(ab, 50, 49, {}, plan)) std::abort();
  Inputs in(n);
  for (auto _ : state) {
    const bool ok = kSimd ? ddpm_step(plan, in.eps, in.x, in.z, in.out)
                          : ddpm_step_ref(plan, in.eps, in.x, in.z, in.out);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(in.out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}

template <bool kSimd>
void BM_DdimStep(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto ab = cosine_alphas_cumprod();
  DdimStepPlan plan;
  if (!make_ddim_step_plan(ab, 90, 80, {}, plan)) std::abort();
  Inputs in(n);
  for (auto _ : state) {
    const bool ok =
        kSimd ? ddim_step(plan, in.eps, in.x, in.out) : ddim_step_ref(plan, in.eps, in.x, in.out);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(in.out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}

template <bool kSimd>
void BM_PhiloxNormal(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::vector<float> z(n);
  std::uint64_t step = 0;
  for (auto _ : state) {
    if (kSimd) {
      philox_normal(7, step++, 0, z);
    } else {
      philox_normal_ref(7, step++, 0, z);
    }
    benchmark::DoNotOptimize(z.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}

}  // namespace

BENCHMARK(BM_DdpmStep<false>)->Name("DdpmStep320/ref")->Arg(320);
BENCHMARK(BM_DdpmStep<true>)->Name("DdpmStep320/simd")->Arg(320);
BENCHMARK(BM_DdpmStep<false>)->Name("DdpmStep4096/ref")->Arg(4096);
BENCHMARK(BM_DdpmStep<true>)->Name("DdpmStep4096/simd")->Arg(4096);
BENCHMARK(BM_DdimStep<false>)->Name("DdimStep320/ref")->Arg(320);
BENCHMARK(BM_DdimStep<true>)->Name("DdimStep320/simd")->Arg(320);
BENCHMARK(BM_DdimStep<false>)->Name("DdimStep4096/ref")->Arg(4096);
BENCHMARK(BM_DdimStep<true>)->Name("DdimStep4096/simd")->Arg(4096);
BENCHMARK(BM_PhiloxNormal<false>)->Name("PhiloxNormal320/ref")->Arg(320);
BENCHMARK(BM_PhiloxNormal<true>)->Name("PhiloxNormal320/simd")->Arg(320);

BENCHMARK_MAIN();
