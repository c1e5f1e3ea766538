#include "kernels/attention.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "kernels/gemm.h"
#include "kernels/linear.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/test_data.h"

namespace gendp::kernels {
namespace {

using test::random_vector;

struct Weights {
  std::vector<float> w_qkv, b_qkv, w_proj, b_proj;
};

// Uniform weights scaled by `gain`/sqrt(D) (gain 3 gives O(1) q, k, v and O(1) scores for
// unit-range tokens; a large gain gives peaked softmax rows).
Weights random_weights(std::size_t dim, float gain, std::mt19937& rng) {
  const float g = gain / std::sqrt(static_cast<float>(dim));
  auto scaled = [&](std::size_t n) {
    auto v = random_vector(n, rng);
    for (auto& e : v) e *= g;
    return v;
  };
  return {scaled(3 * dim * dim), random_vector(3 * dim, rng), scaled(dim * dim),
          random_vector(dim, rng)};
}

// The attention in double (`exact`, accurate to ~1e-15 relative here) and a first-order
// propagation of the float summation bound through it (`bound`). Each stage that sums n
// products in two different orders (and with or without FMA) differs between the two paths
// by at most g(n)·Σ|a·b| with g(n) = 2·(n + 2)·2^-24 (the standard γ_n bound for each side,
// as in the linear/conv tests), plus the propagated input errors:
//   qkv     E = g(D)·(|x|·|W|^T + |b|); q additionally 2u·|q| for its scaling
//   scores  E_s = Σ_c (E_q|k| + |q|E_k) + g(d)·Σ|q||k|
//   softmax E_p_j = p_j·(E_s_j + Σ_l p_l E_s_l)                       (∂p/∂s)
//                 + p_j·(16u + g(T) + 2u·(|s_j - m| + Σ_l p_l|s_l - m|))  (exp ulps, the
//                   rounded exponent s - m, the row sum and the division)
//   P·v     E_o = Σ_j (E_p_j|v_j| + p_j E_v_j) + g(T)·Σ_j p_j|v_j|
//   proj    E_y = Σ_c E_o_c|Wp_c| + g(D)·(Σ_c |o_c||Wp_c| + |bp|)
// bound = 2·E_y: the factor 2 covers the neglected second-order terms (products of relative
// errors of order 1e-6). This bound always holds but compounds worst cases over five stages
// (it is ~1e4-1e6 times the observed error), so the test also requires the optimised path to
// be about as accurate as the reference against `exact` (see expect_matches_ref).
struct ErrorModel {
  std::vector<double> exact, bound;
};

ErrorModel attention_error_model(const AttentionShape& s, const std::vector<float>& x,
                                 const Weights& w) {
  const std::size_t T = s.tokens, D = s.dim, H = s.heads, d = D / H, D3 = 3 * D;
  const double u = std::ldexp(1.0, -24);
  auto g = [&](std::size_t n) { return 2.0 * static_cast<double>(n + 2) * u; };
  std::vector<double> qkv(T * D3), e_qkv(T * D3);
  for (std::size_t t = 0; t < T; ++t) {
    for (std::size_t o = 0; o < D3; ++o) {
      double acc = w.b_qkv[o], aacc = std::fabs(w.b_qkv[o]);
      for (std::size_t i = 0; i < D; ++i) {
        acc += double(x[t * D + i]) * w.w_qkv[o * D + i];
        aacc += std::fabs(double(x[t * D + i]) * w.w_qkv[o * D + i]);
      }
      qkv[t * D3 + o] = acc;
      e_qkv[t * D3 + o] = g(D) * aacc;
    }
  }
  const double scale = attention_scale(d);
  for (std::size_t t = 0; t < T; ++t) {
    for (std::size_t c = 0; c < D; ++c) {
      double& q = qkv[t * D3 + c];
      q *= scale;
      e_qkv[t * D3 + c] = e_qkv[t * D3 + c] * scale + 2.0 * u * std::fabs(q);
    }
  }
  std::vector<double> o(D), e_o(D), sc(T), e_s(T), p(T), e_p(T);
  ErrorModel out{std::vector<double>(T * D), std::vector<double>(T * D)};
  for (std::size_t t = 0; t < T; ++t) {
    for (std::size_t h = 0; h < H; ++h) {
      const double* q = &qkv[t * D3 + h * d];
      const double* eq = &e_qkv[t * D3 + h * d];
      double m = -std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < T; ++j) {
        const double* k = &qkv[j * D3 + D + h * d];
        const double* ek = &e_qkv[j * D3 + D + h * d];
        double acc = 0, aacc = 0, prop = 0;
        for (std::size_t c = 0; c < d; ++c) {
          acc += q[c] * k[c];
          aacc += std::fabs(q[c] * k[c]);
          prop += eq[c] * std::fabs(k[c]) + std::fabs(q[c]) * ek[c];
        }
        sc[j] = acc;
        e_s[j] = prop + g(d) * aacc;
        m = std::max(m, acc);
      }
      double sum = 0;
      for (std::size_t j = 0; j < T; ++j) sum += (p[j] = std::exp(sc[j] - m));
      double mean_es = 0, mean_gap = 0;
      for (std::size_t j = 0; j < T; ++j) {
        p[j] /= sum;
        mean_es += p[j] * e_s[j];
        mean_gap += p[j] * std::fabs(sc[j] - m);
      }
      for (std::size_t j = 0; j < T; ++j) {
        e_p[j] = p[j] * (e_s[j] + mean_es) +
                 p[j] * (16.0 * u + g(T) + 2.0 * u * (std::fabs(sc[j] - m) + mean_gap));
      }
      for (std::size_t c = 0; c < d; ++c) {
        double acc = 0, aacc = 0, prop = 0;
        for (std::size_t j = 0; j < T; ++j) {
          const double v = qkv[j * D3 + 2 * D + h * d + c];
          const double ev = e_qkv[j * D3 + 2 * D + h * d + c];
          acc += p[j] * v;
          aacc += p[j] * std::fabs(v);
          prop += e_p[j] * std::fabs(v) + p[j] * ev;
        }
        o[h * d + c] = acc;
        e_o[h * d + c] = prop + g(T) * aacc;
      }
    }
    for (std::size_t r = 0; r < D; ++r) {
      double acc = w.b_proj[r], aacc = std::fabs(w.b_proj[r]), prop = 0;
      for (std::size_t c = 0; c < D; ++c) {
        const double a = std::fabs(double(w.w_proj[r * D + c]));
        acc += o[c] * w.w_proj[r * D + c];
        aacc += std::fabs(o[c]) * a;
        prop += e_o[c] * a;
      }
      out.exact[t * D + r] = acc;
      out.bound[t * D + r] = 2.0 * (prop + g(D) * aacc);
    }
  }
  return out;
}

// Optimised vs reference on random data. Two checks:
//   * every |y - y_ref| is within the rigorous first-order bound above;
//   * accuracy: the optimised path's worst error against the double evaluation is at most
//     4× the reference's own worst error (+ 4 ulp of max|y| so that a lucky, nearly exact
//     reference cannot fail it). Both are float evaluations of the same formula; the
//     optimised one sums in shorter blocks with FMAs (usually more accurate) and uses a
//     1-2 ulp SIMD exp, so a factor 4 leaves room for rounding luck while a real indexing or
//     scaling bug (errors ~1e-1, or a 10-100× loss of accuracy) fails it.
void expect_matches_ref(const AttentionShape& s, float gain, bool with_bias, std::mt19937& rng) {
  const std::size_t T = s.tokens, D = s.dim;
  const auto x = random_vector(T * D, rng);
  const Weights w = random_weights(D, gain, rng);
  const float* bq = with_bias ? w.b_qkv.data() : nullptr;
  const float* bp = with_bias ? w.b_proj.data() : nullptr;
  std::vector<float> y_ref(T * D), y(T * D, 99.0f);
  std::vector<float> ref_scratch(attention_ref_scratch_floats(s)),
      scratch(attention_scratch_floats(s));
  EXPECT_TRUE(attention_ref(s, x.data(), w.w_qkv.data(), bq, w.w_proj.data(), bp, y_ref.data(),
                            ref_scratch));
  EXPECT_TRUE(attention(s, x.data(), w.w_qkv.data(), bq, w.w_proj.data(), bp, y.data(), scratch));
  Weights wb = w;
  if (!with_bias) {
    std::fill(wb.b_qkv.begin(), wb.b_qkv.end(), 0.0f);
    std::fill(wb.b_proj.begin(), wb.b_proj.end(), 0.0f);
  }
  const ErrorModel model = attention_error_model(s, x, wb);
  double worst = 0.0, worst_ratio = 0.0, err_opt = 0.0, err_ref = 0.0, max_y = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double err = std::fabs(double(y[i]) - y_ref[i]);
    worst = std::max(worst, err);
    worst_ratio = std::max(worst_ratio, err / model.bound[i]);
    err_opt = std::max(err_opt, std::fabs(y[i] - model.exact[i]));
    err_ref = std::max(err_ref, std::fabs(y_ref[i] - model.exact[i]));
    max_y = std::max(max_y, std::fabs(model.exact[i]));
    EXPECT_LE(err, model.bound[i]) << "T=" << T << " D=" << D << " H=" << s.heads << " at " << i
                                   << ": " << y[i] << " vs " << y_ref[i];
    if (!(err <= model.bound[i])) break;
  }
  EXPECT_LE(err_opt, 4.0 * err_ref + 4.0 * std::ldexp(max_y, -24))
      << "T=" << T << " D=" << D << " H=" << s.heads;
  std::printf(
      "[ attention ] T=%zu D=%zu H=%zu gain=%g bias=%d: max|y| %.3g, max|opt-ref| %.3g "
      "(%.2g of bound), vs double: opt %.3g ref %.3g\n",
      T, D, s.heads, gain, int(with_bias), max_y, worst, worst_ratio, err_opt, err_ref);
}

TEST(Attention, MatchesReferenceOnAwkwardSizes) {
  std::mt19937 rng(61);
  const std::size_t tokens[] = {1, 5, 37, 197};
  const AttentionShape dims[] = {{0, 64, 1}, {0, 64, 4}, {0, 384, 6}};
  int i = 0;
  for (std::size_t t : tokens) {
    for (AttentionShape s : dims) {
      s.tokens = t;
      expect_matches_ref(s, 3.0f, i++ % 3 != 2, rng);
    }
  }
}

TEST(Attention, MatchesReferenceOnOddHeadSizes) {
  std::mt19937 rng(62);
  // d = 3 and d = 40 (scale not a power of two), off-width T and D.
  expect_matches_ref({17, 9, 3}, 3.0f, true, rng);
  expect_matches_ref({33, 120, 3}, 3.0f, false, rng);
  expect_matches_ref({16, 32, 2}, 3.0f, true, rng);
}

TEST(Attention, MatchesReferenceWithPeakedSoftmax) {
  std::mt19937 rng(63);
  // Weights 8× larger: scores of order 60, nearly one-hot softmax rows.
  expect_matches_ref({197, 384, 6}, 24.0f, true, rng);
  expect_matches_ref({37, 64, 4}, 24.0f, true, rng);
}

TEST(AttentionRef, HandComputedTwoTokensIdentityWeights) {
  // T = 2, D = 2, H = 1, Wqkv = [I; I; I], no qkv bias, Wproj = I, bproj = (0.5, -1):
  // q = k = v = x, scores = x·x^T / sqrt(2), y = softmax(scores)·x + bproj.
  const AttentionShape s{2, 2, 1};
  const float x[] = {1, 0, 0, 2};
  const float w_qkv[] = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1};
  const float w_proj[] = {1, 0, 0, 1};
  const float b_proj[] = {0.5f, -1.0f};
  const double r = 1.0 / std::sqrt(2.0);
  // Row 0: scores (r, 0) -> p = (σ(r), 1 - σ(r)); y0 = (p0·1 + 0.5, p1·2 - 1).
  // Row 1: scores (0, 4r) -> p = (1 - σ(4r), σ(4r)); y1 = (p0 + 0.5, 2·p1 - 1).
  auto sigmoid = [](double z) { return 1.0 / (1.0 + std::exp(-z)); };
  const double expected[] = {sigmoid(r) + 0.5, 2.0 * (1.0 - sigmoid(r)) - 1.0,
                             (1.0 - sigmoid(4 * r)) + 0.5, 2.0 * sigmoid(4 * r) - 1.0};
  float y_ref[4], y[4];
  std::vector<float> ref_scratch(attention_ref_scratch_floats(s)),
      scratch(attention_scratch_floats(s));
  ASSERT_TRUE(attention_ref(s, x, w_qkv, nullptr, w_proj, b_proj, y_ref, ref_scratch));
  ASSERT_TRUE(attention(s, x, w_qkv, nullptr, w_proj, b_proj, y, scratch));
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(y_ref[i], expected[i], 1e-6) << i;
    EXPECT_NEAR(y[i], expected[i], 1e-6) << i;
  }
}

TEST(AttentionRef, SingleTokenIsProjectedValue) {
  // T = 1: the softmax weight is exactly 1, so y = (x·Wv^T + bv)·Wproj^T + bproj, bit for bit
  // the same loops as two linear_ref calls.
  std::mt19937 rng(64);
  const AttentionShape s{1, 64, 4};
  const auto x = random_vector(64, rng);
  const Weights w = random_weights(64, 3.0f, rng);
  std::vector<float> v(64), expected(64), y(64), scratch(attention_ref_scratch_floats(s));
  linear_ref(1, 64, 64, x.data(), w.w_qkv.data() + 2 * 64 * 64, w.b_qkv.data() + 2 * 64, v.data());
  linear_ref(1, 64, 64, v.data(), w.w_proj.data(), w.b_proj.data(), expected.data());
  ASSERT_TRUE(attention_ref(s, x.data(), w.w_qkv.data(), w.b_qkv.data(), w.w_proj.data(),
                            w.b_proj.data(), y.data(), scratch));
  EXPECT_EQ(y, expected);
}

TEST(Attention, ShapeValidationTouchesNothing) {
  const float x[16] = {}, w[64] = {};
  std::vector<float> y(16, 7.0f), scratch(4096, 3.0f);
  const AttentionShape bad[] = {{0, 4, 1}, {4, 4, 0}, {4, 0, 1}, {4, 6, 4}, {4, 4, 3}};
  for (const AttentionShape& s : bad) {
    EXPECT_FALSE(attention_shape_valid(s));
    EXPECT_EQ(attention_scratch_floats(s), 0u);
    EXPECT_EQ(attention_ref_scratch_floats(s), 0u);
    EXPECT_FALSE(attention(s, x, w, nullptr, w, nullptr, y.data(), scratch));
    EXPECT_FALSE(attention_ref(s, x, w, nullptr, w, nullptr, y.data(), scratch));
  }
  const AttentionShape ok{4, 4, 2};
  ASSERT_TRUE(attention_shape_valid(ok));
  ASSERT_LE(attention_scratch_floats(ok), scratch.size());
  EXPECT_FALSE(attention(ok, nullptr, w, nullptr, w, nullptr, y.data(), scratch));
  EXPECT_FALSE(attention(ok, x, nullptr, nullptr, w, nullptr, y.data(), scratch));
  EXPECT_FALSE(attention(ok, x, w, nullptr, nullptr, nullptr, y.data(), scratch));
  EXPECT_FALSE(attention(ok, x, w, nullptr, w, nullptr, nullptr, scratch));
  EXPECT_FALSE(attention_ref(ok, nullptr, w, nullptr, w, nullptr, y.data(), scratch));
  EXPECT_FALSE(attention_ref(ok, x, w, nullptr, w, nullptr, nullptr, scratch));
  // One float short of the scratch: false.
  const std::span<float> all(scratch);
  EXPECT_FALSE(attention(ok, x, w, nullptr, w, nullptr, y.data(),
                         all.first(attention_scratch_floats(ok) - 1)));
  EXPECT_FALSE(attention_ref(ok, x, w, nullptr, w, nullptr, y.data(),
                             all.first(attention_ref_scratch_floats(ok) - 1)));
  for (float v : y) EXPECT_EQ(v, 7.0f);
  for (float v : scratch) EXPECT_EQ(v, 3.0f);
  // The valid call then succeeds.
  EXPECT_TRUE(attention(ok, x, w, nullptr, w, nullptr, y.data(), scratch));
  for (float v : y) EXPECT_EQ(v, 0.0f);
}

TEST(Attention, ScratchStaysWithinOneHeadAtATime) {
  // At most 3·T·D (qkv) + T·T (one head's scores) + the largest GEMM packing need + slack.
  for (const AttentionShape s : {AttentionShape{769, 384, 6}, AttentionShape{197, 384, 6},
                                 AttentionShape{37, 64, 4}, AttentionShape{1, 64, 1}}) {
    const std::size_t T = s.tokens, D = s.dim, d = D / s.heads;
    const std::size_t gemm =
        std::max({gemm_scratch_floats(T, 3 * D, D), gemm_scratch_floats(T, T, d),
                  gemm_scratch_floats(T, d, T), gemm_scratch_floats(T, D, D)});
    EXPECT_LE(attention_scratch_floats(s), 3 * T * D + T * T + gemm + 3 * 16) << T;
    EXPECT_GE(attention_scratch_floats(s), 3 * T * D + T * T) << T;
  }
}

TEST(Attention, NonFiniteTokenMakesEveryRowNaN) {
  std::mt19937 rng(65);
  const AttentionShape s{5, 64, 4};
  auto x = random_vector(5 * 64, rng);
  const Weights w = random_weights(64, 3.0f, rng);
  std::vector<float> y(5 * 64), scratch(attention_scratch_floats(s)),
      ref_scratch(attention_ref_scratch_floats(s));
  for (float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    x[3 * 64 + 10] = bad;
    for (bool ref : {false, true}) {
      std::fill(y.begin(), y.end(), 0.0f);
      ASSERT_TRUE(ref ? attention_ref(s, x.data(), w.w_qkv.data(), w.b_qkv.data(), w.w_proj.data(),
                                      w.b_proj.data(), y.data(), ref_scratch)
                      : attention(s, x.data(), w.w_qkv.data(), w.b_qkv.data(), w.w_proj.data(),
                                  w.b_proj.data(), y.data(), scratch));
      for (std::size_t i = 0; i < y.size(); ++i) {
        EXPECT_TRUE(std::isnan(y[i])) << (ref ? "ref" : "opt") << " bad=" << bad << " at " << i;
      }
    }
  }
}

TEST(Attention, StaleNaNInOutputAndScratchIsNeverRead) {
  std::mt19937 rng(66);
  const AttentionShape s{37, 64, 4};
  const auto x = random_vector(37 * 64, rng);
  const Weights w = random_weights(64, 3.0f, rng);
  const std::size_t need = attention_scratch_floats(s);
  std::vector<float> clean(37 * 64), dirty(37 * 64, std::numeric_limits<float>::quiet_NaN());
  std::vector<float> s0(need, 0.0f), s1(need + 1, std::numeric_limits<float>::quiet_NaN());
  ASSERT_TRUE(attention(s, x.data(), w.w_qkv.data(), w.b_qkv.data(), w.w_proj.data(),
                        w.b_proj.data(), clean.data(), s0));
  // Misaligned scratch (offset by one float) is also fine.
  ASSERT_TRUE(attention(s, x.data(), w.w_qkv.data(), w.b_qkv.data(), w.w_proj.data(),
                        w.b_proj.data(), dirty.data(), std::span<float>(s1).subspan(1)));
  EXPECT_EQ(clean, dirty);
}

TEST(Attention, AllocatesNothing) {
  std::mt19937 rng(67);
  const AttentionShape small{37, 64, 4}, vit{197, 384, 6};
  const auto x = random_vector(197 * 384, rng);
  const Weights w = random_weights(384, 3.0f, rng);
  std::vector<float> y(197 * 384), scratch(attention_scratch_floats(vit)),
      ref_scratch(attention_ref_scratch_floats(vit));
  ASSERT_GE(scratch.size(), attention_scratch_floats(small));
  test::AllocCounter counter;
  for (int i = 0; i < 20; ++i) {
    attention(small, x.data(), w.w_qkv.data(), w.b_qkv.data(), w.w_proj.data(), w.b_proj.data(),
              y.data(), scratch);
    attention_ref(small, x.data(), w.w_qkv.data(), w.b_qkv.data(), w.w_proj.data(), w.b_proj.data(),
                  y.data(), ref_scratch);
  }
  for (int i = 0; i < 3; ++i) {
    attention(vit, x.data(), w.w_qkv.data(), w.b_qkv.data(), w.w_proj.data(), w.b_proj.data(),
              y.data(), scratch);
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
