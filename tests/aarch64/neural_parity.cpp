// Neural-op and diffusion kernels, optimised against reference on the machine it runs on
// (tests/aarch64/check.sh runs it natively and under qemu-aarch64, where xsimd maps to
// NEON). Summation-order kernels are held to a bound relative to the output scale; the
// others must match bit for bit. Exits 1 on any miss.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "kernels/activations.h"
#include "kernels/attention.h"
#include "kernels/conv1d.h"
#include "kernels/conv_transpose1d.h"
#include "kernels/ddim_step.h"
#include "kernels/ddpm_step.h"
#include "kernels/diffusion_schedule.h"
#include "kernels/gemm.h"
#include "kernels/group_max.h"
#include "kernels/half_float.h"
#include "kernels/linear.h"
#include "kernels/norm.h"
#include "kernels/philox.h"
#include "kernels/sinusoidal_embedding.h"
#include "tests/aarch64/check_support.h"

namespace {
using namespace gendp;
using namespace gendp::kernels;

using check::Lcg;

int failures = 0;

// tol < 0: bit for bit; else max |ref - opt| <= tol * max(1, max |ref|).
void expect_close(const char* name, const std::vector<float>& ref, const std::vector<float>& opt,
                  double tol) {
  double worst = 0, scale = 1;
  bool same = ref.size() == opt.size();
  for (std::size_t i = 0; same && i < ref.size(); ++i) {
    scale = std::max(scale, static_cast<double>(std::abs(ref[i])));
    worst = std::max(worst, std::abs(static_cast<double>(ref[i]) - opt[i]));
  }
  bool ok = same;
  if (tol < 0) {
    ok = same &&
         (ref.empty() || std::memcmp(ref.data(), opt.data(), ref.size() * sizeof(float)) == 0);
  } else {
    ok = same && worst <= tol * scale;
  }
  if (!ok) ++failures;
  std::printf("%-22s %-4s max error %.3g (scale %.3g, %s)\n", name, ok ? "ok" : "MISS", worst,
              scale, tol < 0 ? "bit for bit" : "bounded");
}

}  // namespace

int main() {
  Lcg rng{11};
  {  // GEMM, packed and dot paths, sizes off the SIMD widths.
    const std::size_t m = 67, n = 45, k = 131;
    const auto a = rng.vec(m * k), b = rng.vec(k * n);
    std::vector<float> c0(m * n), c1(m * n);
    GemmArgs g{m, n, k, a.data(), k, false, b.data(), n, false, c0.data(), n, 0.0f};
    gemm_ref(g);
    g.c = c1.data();
    std::vector<float> scratch(gemm_scratch_floats(m, n, k));
    gemm(g, scratch);
    expect_close("gemm 67x45x131", c0, c1, 1e-5);
  }
  {  // conv1d same (K 5), stride-2 downsample, conv-transpose upsample, linear.
    const std::size_t c = 37, l = 13;
    const auto x = rng.vec(c * l), w = rng.vec(c * c * 5), w3 = rng.vec(c * c * 3),
               bias = rng.vec(c);
    const Conv1dShape same = conv1d_same_shape(c, c, l, 5);
    std::vector<float> y0(c * l), y1(c * l), s(conv1d_scratch_floats(same));
    conv1d_ref(same, x.data(), w.data(), bias.data(), y0.data());
    conv1d(same, x.data(), w.data(), bias.data(), y1.data(), s);
    expect_close("conv1d same k5", y0, y1, 1e-5);
    const Conv1dShape down = conv1d_downsample_shape(c, l);
    const std::size_t lo = conv1d_out_length(down);
    std::vector<float> d0(c * lo), d1(c * lo), ds(conv1d_scratch_floats(down));
    conv1d_ref(down, x.data(), w3.data(), bias.data(), d0.data());
    conv1d(down, x.data(), w3.data(), bias.data(), d1.data(), ds);
    expect_close("conv1d stride 2", d0, d1, 1e-5);
    const auto wt = rng.vec(c * c * 4);
    const ConvTranspose1dShape up = conv_transpose1d_upsample_shape(c, l);
    std::vector<float> u0(c * 2 * l), u1(c * 2 * l), us(conv_transpose1d_scratch_floats(up));
    conv_transpose1d_ref(up, x.data(), wt.data(), bias.data(), u0.data());
    conv_transpose1d(up, x.data(), wt.data(), bias.data(), u1.data(), us);
    expect_close("conv_transpose1d", u0, u1, 1e-5);
    const auto wl = rng.vec(29 * c);
    std::vector<float> l0(l * 29), l1(l * 29), ls(linear_scratch_floats(l, c, 29));
    linear_ref(l, c, 29, x.data(), wl.data(), bias.data(), l0.data());
    linear(l, c, 29, x.data(), wl.data(), bias.data(), l1.data(), ls);
    expect_close("linear", l0, l1, 1e-5);
  }
  {  // Norms and activations.
    const std::size_t c = 24, l = 19;
    const auto x = rng.vec(c * l), gamma = rng.vec(c), beta = rng.vec(c);
    std::vector<float> a(c * l), b(c * l);
    group_norm_ref(8, c, l, x.data(), gamma.data(), beta.data(), a.data());
    group_norm(8, c, l, x.data(), gamma.data(), beta.data(), b.data());
    expect_close("group_norm", a, b, 2e-6);
    const auto g2 = rng.vec(l), b2 = rng.vec(l);
    layer_norm_ref(c, l, x.data(), g2.data(), b2.data(), a.data());
    layer_norm(c, l, x.data(), g2.data(), b2.data(), b.data());
    expect_close("layer_norm", a, b, 2e-6);
    std::vector<float> big = rng.vec(c * l);
    for (auto& v : big) v *= 12.0f;
    mish_ref(big.data(), a.data(), a.size());
    mish(big.data(), b.data(), b.size());
    expect_close("mish", a, b, 1e-6);
    gelu_ref(big.data(), a.data(), a.size());
    gelu(big.data(), b.data(), b.size());
    expect_close("gelu", a, b, 1e-6);
    relu_ref(big.data(), a.data(), a.size());
    relu(big.data(), b.data(), b.size());
    expect_close("relu", a, b, -1);
    softmax_rows_ref(c, l, big.data(), a.data());
    softmax_rows(c, l, big.data(), b.data());
    expect_close("softmax_rows", a, b, 2e-6);
    std::vector<float> m0(c * 3), m1(c * 3);
    group_max_ref(c, 3, 6, big.data(), m0.data());
    group_max(c, 3, 6, big.data(), m1.data());
    expect_close("group_max", m0, m1, -1);
    std::vector<float> t = {0.0f, 1.0f, 17.0f, 99.0f}, e0(4 * 128), e1(4 * 128);
    sinusoidal_embedding_ref(t.data(), 4, 128, e0.data());
    sinusoidal_embedding(t.data(), 4, 128, e1.data());
    expect_close("sinusoidal_embedding", e0, e1, 1e-5);
  }
  {  // Multi-head attention (DINOv2 block), T and D off the SIMD widths.
    const AttentionShape s{37, 64, 4};
    const auto x = rng.vec(37 * 64), wqkv = rng.vec(3 * 64 * 64), bqkv = rng.vec(3 * 64);
    const auto wp = rng.vec(64 * 64), bp = rng.vec(64);
    std::vector<float> a(37 * 64), b(37 * 64), sr(attention_ref_scratch_floats(s)),
        so(attention_scratch_floats(s));
    if (!attention_ref(s, x.data(), wqkv.data(), bqkv.data(), wp.data(), bp.data(), a.data(), sr) ||
        !attention(s, x.data(), wqkv.data(), bqkv.data(), wp.data(), bp.data(), b.data(), so)) {
      return 2;
    }
    expect_close("attention 37x64h4", a, b, 1e-5);
  }
  {  // Every F16 and BF16 bit pattern to float.
    std::vector<std::uint16_t> all(65536);
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint16_t>(i);
    std::vector<float> a(all.size()), b(all.size());
    f16_to_f32_ref(all.data(), a.data(), all.size());
    f16_to_f32(all.data(), b.data(), all.size());
    expect_close("f16_to_f32", a, b, -1);
    bf16_to_f32_ref(all.data(), a.data(), all.size());
    bf16_to_f32(all.data(), b.data(), all.size());
    expect_close("bf16_to_f32", a, b, -1);
  }
  {  // Diffusion steps on the 100-step cosine schedule and Philox normals.
    std::vector<double> betas(100), alphas(100), cumprod(100);
    make_schedule(ScheduleConfig{}, betas, alphas, cumprod);
    const std::size_t n = 16 * 10 * 2 + 3;
    const auto eps = rng.vec(n), xt = rng.vec(n), z = rng.vec(n);
    std::vector<float> a(n), b(n);
    DdpmStepPlan dp;
    if (!make_ddpm_step_plan(cumprod, 57, 56, DdpmOptions{}, dp)) return 2;
    if (!ddpm_step_ref(dp, eps, xt, z, a) || !ddpm_step(dp, eps, xt, z, b)) return 2;
    expect_close("ddpm_step", a, b, -1);
    DdimStepPlan ip;
    if (!make_ddim_step_plan(cumprod, 90, 80, DdimOptions{}, ip)) return 2;
    if (!ddim_step_ref(ip, eps, xt, a) || !ddim_step(ip, eps, xt, b)) return 2;
    expect_close("ddim_step", a, b, -1);
    std::vector<float> p0(1001), p1(1001);
    philox_normal_ref(42, 7, 3, p0);
    philox_normal(42, 7, 3, p1);
    expect_close("philox_normal", p0, p1, -1);
  }
  return failures == 0 ? 0 : 1;
}
