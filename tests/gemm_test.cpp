#include "kernels/gemm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <vector>

#include "tests/support/alloc_counter.h"
#include "tests/support/test_data.h"

namespace gendp::kernels {
namespace {

using test::abs_of;
using test::random_vector;

// Both sides compute c_ij = Σ_p a_ip b_pj (+ beta c_ij) in float in different orders; each
// is within γ_{k+1}·(Σ_p |a_ip b_pj| + |beta c_ij|) of the exact value (Higham, γ_n ≈ n·2^-24),
// so they differ by at most twice that. The bound is computed per element.
void expect_matches_ref(GemmArgs g, const std::vector<float>& a, const std::vector<float>& b,
                        const std::vector<float>& c0, const char* what) {
  std::vector<float> c_ref = c0, c_opt = c0, bound = abs_of(c0);
  const std::vector<float> abs_a = abs_of(a), abs_b = abs_of(b);

  GemmArgs gb = g;
  gb.a = abs_a.data();
  gb.b = abs_b.data();
  gb.c = bound.data();
  gb.beta = std::fabs(g.beta);
  ASSERT_TRUE(gemm_ref(gb));

  g.c = c_ref.data();
  ASSERT_TRUE(gemm_ref(g));
  std::vector<float> scratch(gemm_scratch_floats(g.m, g.n, g.k));
  g.c = c_opt.data();
  ASSERT_TRUE(gemm(g, scratch));

  const double gamma = 2.0 * static_cast<double>(g.k + 2) * std::ldexp(1.0, -24);
  for (std::size_t i = 0; i < g.m; ++i) {
    for (std::size_t j = 0; j < g.n; ++j) {
      const std::size_t idx = i * g.ldc + j;
      const double tol = gamma * bound[idx] + 1e-30;
      ASSERT_NEAR(c_opt[idx], c_ref[idx], tol)
          << what << " m=" << g.m << " n=" << g.n << " k=" << g.k << " ta=" << g.trans_a
          << " tb=" << g.trans_b << " beta=" << g.beta << " at (" << i << "," << j << ")";
    }
  }
  // Padding columns between n and ldc are never touched.
  for (std::size_t i = 0; i < g.m; ++i) {
    for (std::size_t j = g.n; j < g.ldc; ++j) {
      ASSERT_EQ(c_opt[i * g.ldc + j], c0[i * g.ldc + j]);
    }
  }
}

TEST(GemmRef, HandComputed2x3x2) {
  // [1 2 3; 4 5 6] · [7 8; 9 10; 11 12] = [58 64; 139 154]
  const float a[] = {1, 2, 3, 4, 5, 6};
  const float b[] = {7, 8, 9, 10, 11, 12};
  float c[4] = {1, 1, 1, 1};
  ASSERT_TRUE(gemm_ref({.m = 2,
                        .n = 2,
                        .k = 3,
                        .a = a,
                        .lda = 3,
                        .b = b,
                        .ldb = 2,
                        .c = c,
                        .ldc = 2,
                        .beta = 0.5f}));
  EXPECT_EQ(c[0], 58.5f);
  EXPECT_EQ(c[1], 64.5f);
  EXPECT_EQ(c[2], 139.5f);
  EXPECT_EQ(c[3], 154.5f);
  // The same product through A^T (stored 3×2) and B^T (stored 2×3).
  const float at[] = {1, 4, 2, 5, 3, 6};
  const float bt[] = {7, 9, 11, 8, 10, 12};
  float d[4];
  ASSERT_TRUE(gemm_ref({.m = 2,
                        .n = 2,
                        .k = 3,
                        .a = at,
                        .lda = 2,
                        .trans_a = true,
                        .b = bt,
                        .ldb = 3,
                        .trans_b = true,
                        .c = d,
                        .ldc = 2}));
  EXPECT_EQ(d[0], 58.0f);
  EXPECT_EQ(d[1], 64.0f);
  EXPECT_EQ(d[2], 139.0f);
  EXPECT_EQ(d[3], 154.0f);
}

TEST(Gemm, MatchesReferenceOnAllPathsAndAwkwardSizes) {
  std::mt19937 rng(1234);
  const std::size_t sizes[] = {1, 7, 17, 33, 100};
  for (std::size_t m : sizes) {
    for (std::size_t n : sizes) {
      for (std::size_t k : sizes) {
        for (int t = 0; t < 4; ++t) {
          const bool ta = t & 1, tb = t & 2;
          const std::size_t lda = (ta ? m : k) + 3, ldb = (tb ? k : n) + 1, ldc = n + 2;
          const auto a = random_vector((ta ? k : m) * lda, rng);
          const auto b = random_vector((tb ? n : k) * ldb, rng);
          const auto c0 = random_vector(m * ldc, rng);
          const float beta = (m + n + k + t) % 3 == 0 ? 0.0f : ((m + k) % 2 ? 1.0f : -0.75f);
          expect_matches_ref({.m = m,
                              .n = n,
                              .k = k,
                              .a = a.data(),
                              .lda = lda,
                              .trans_a = ta,
                              .b = b.data(),
                              .ldb = ldb,
                              .trans_b = tb,
                              .ldc = ldc,
                              .beta = beta},
                             a, b, c0, "awkward");
        }
      }
    }
  }
}

TEST(Gemm, MatchesReferenceOnRuntimeShapes) {
  std::mt19937 rng(99);
  struct Shape {
    std::size_t m, n, k;
    bool ta, tb;
  };
  const Shape shapes[] = {
      {256, 256, 256, false, false},   // packed, wide tile
      {300, 1100, 270, false, false},  // more than one MC, NC and KC block
      {256, 16, 1280, false, true},    // conv1d C=256 L=16 K=5 (dot path)
      {1024, 16, 256, true, false},    // conv-transpose (A read in place)
      {1, 1024, 256, false, true},     // Linear on one row (dot strip)
      {1024, 3, 256, false, true},     // dot strip the other way
      {257, 1152, 384, false, true},   // ViT tokens (packed, transposed B)
      {40, 50, 600, true, true},
  };
  for (const Shape& s : shapes) {
    const std::size_t lda = s.ta ? s.m : s.k, ldb = s.tb ? s.k : s.n;
    const auto a = random_vector((s.ta ? s.k : s.m) * lda, rng);
    const auto b = random_vector((s.tb ? s.n : s.k) * ldb, rng);
    const auto c0 = random_vector(s.m * s.n, rng);
    for (float beta : {0.0f, 1.0f}) {
      expect_matches_ref({.m = s.m,
                          .n = s.n,
                          .k = s.k,
                          .a = a.data(),
                          .lda = lda,
                          .trans_a = s.ta,
                          .b = b.data(),
                          .ldb = ldb,
                          .trans_b = s.tb,
                          .ldc = s.n,
                          .beta = beta},
                         a, b, c0, "runtime");
    }
  }
}

TEST(Gemm, BetaZeroNeverReadsC) {
  std::mt19937 rng(5);
  for (std::size_t n : {3u, 16u, 40u}) {
    const std::size_t m = 20, k = 33;
    for (bool tb : {false, true}) {
      const auto a = random_vector(m * k, rng), b = random_vector(k * n, rng);
      std::vector<float> c(m * n, std::numeric_limits<float>::quiet_NaN());
      std::vector<float> scratch(gemm_scratch_floats(m, n, k));
      ASSERT_TRUE(gemm({.m = m,
                        .n = n,
                        .k = k,
                        .a = a.data(),
                        .lda = k,
                        .b = b.data(),
                        .ldb = tb ? k : n,
                        .trans_b = tb,
                        .c = c.data(),
                        .ldc = n},
                       scratch));
      for (float v : c) ASSERT_FALSE(std::isnan(v));
    }
  }
}

TEST(Gemm, EdgeCases) {
  std::vector<float> scratch(gemm_scratch_floats(4, 4, 4));
  float a[16] = {}, b[16] = {};
  float c[16];
  // m == 0 / n == 0: no-op, even with null pointers.
  EXPECT_TRUE(gemm({.m = 0, .n = 4, .k = 4}, scratch));
  EXPECT_TRUE(gemm_ref({.m = 4, .n = 0, .k = 4}));
  EXPECT_EQ(gemm_scratch_floats(0, 5, 5), 0u);
  // k == 0: C = beta·C; beta == 0 writes zeros over NaN.
  for (float& v : c) v = 2.0f;
  EXPECT_TRUE(gemm({.m = 4, .n = 4, .k = 0, .c = c, .ldc = 4, .beta = 0.5f}, scratch));
  for (float v : c) EXPECT_EQ(v, 1.0f);
  for (float& v : c) v = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(gemm_ref({.m = 4, .n = 4, .k = 0, .c = c, .ldc = 4}));
  for (float v : c) EXPECT_EQ(v, 0.0f);
  // Bad leading dimensions, null operands, too little scratch: false, C untouched.
  for (float& v : c) v = 7.0f;
  const GemmArgs ok{.m = 4, .n = 4, .k = 4, .a = a, .lda = 4, .b = b, .ldb = 4, .c = c, .ldc = 4};
  GemmArgs bad = ok;
  bad.lda = 3;
  EXPECT_FALSE(gemm(bad, scratch));
  EXPECT_FALSE(gemm_ref(bad));
  bad = ok;
  bad.trans_b = true;
  bad.ldb = 3;
  EXPECT_FALSE(gemm(bad, scratch));
  bad = ok;
  bad.ldc = 2;
  EXPECT_FALSE(gemm(bad, scratch));
  bad = ok;
  bad.b = nullptr;
  EXPECT_FALSE(gemm(bad, scratch));
  EXPECT_FALSE(gemm(ok, std::span<float>(scratch.data(), scratch.size() - 1)));
  for (float v : c) EXPECT_EQ(v, 7.0f);
  EXPECT_TRUE(gemm(ok, scratch));
  for (float v : c) EXPECT_EQ(v, 0.0f);
}

TEST(Gemm, ScratchIsBoundedAndAnyAlignmentWorks) {
  EXPECT_LE(gemm_scratch_floats(100000, 100000, 100000), 310000u);
  // The dot path (A·B^T with a small m or n) packs nothing and needs no scratch at all.
  std::mt19937 rng0(2);
  const auto a = random_vector(3 * 64, rng0), b = random_vector(50 * 64, rng0);
  std::vector<float> c(3 * 50), c_ref(3 * 50);
  const GemmArgs dot{.m = 3,
                     .n = 50,
                     .k = 64,
                     .a = a.data(),
                     .lda = 64,
                     .b = b.data(),
                     .ldb = 64,
                     .trans_b = true,
                     .c = c.data(),
                     .ldc = 50};
  EXPECT_EQ(gemm_scratch_floats(dot), 0u);
  EXPECT_GT(gemm_scratch_floats(3, 50, 64), 0u);
  ASSERT_TRUE(gemm(dot, {}));
  GemmArgs dot_ref = dot;
  dot_ref.c = c_ref.data();
  ASSERT_TRUE(gemm_ref(dot_ref));
  for (std::size_t i = 0; i < c.size(); ++i) ASSERT_NEAR(c[i], c_ref[i], 1e-5f);
  std::mt19937 rng(3);
  const std::size_t m = 50, n = 70, k = 90;
  const auto a2 = random_vector(m * k, rng), b2 = random_vector(k * n, rng);
  std::vector<float> c2_ref(m * n), c2(m * n);
  GemmArgs gr{.m = m,
              .n = n,
              .k = k,
              .a = a2.data(),
              .lda = k,
              .b = b2.data(),
              .ldb = n,
              .c = c2_ref.data(),
              .ldc = n};
  ASSERT_TRUE(gemm_ref(gr));
  std::vector<float> big(gemm_scratch_floats(m, n, k) + 8);
  for (std::size_t offset = 0; offset < 8; ++offset) {  // 4-byte steps off 64-byte alignment
    GemmArgs go = gr;
    go.c = c2.data();
    ASSERT_TRUE(gemm(go, std::span<float>(big.data() + offset, big.size() - offset)));
    for (std::size_t i = 0; i < m * n; ++i) ASSERT_NEAR(c2[i], c2_ref[i], 1e-4f);
  }
}

TEST(Gemm, AllocatesNothing) {
  std::mt19937 rng(8);
  const std::size_t m = 64, n = 48, k = 80;
  const auto a = random_vector(m * k, rng), b = random_vector(k * n, rng);
  std::vector<float> c(m * n), scratch(gemm_scratch_floats(m, n, k));
  test::AllocCounter counter;
  for (int i = 0; i < 200; ++i) {
    const bool ta = i & 1, tb = i & 2;
    gemm({.m = m,
          .n = n,
          .k = k,
          .a = a.data(),
          .lda = ta ? m : k,
          .trans_a = ta,
          .b = b.data(),
          .ldb = tb ? k : n,
          .trans_b = tb,
          .c = c.data(),
          .ldc = n,
          .beta = 1.0f},
         scratch);
    gemm({.m = 2,
          .n = n,
          .k = k,
          .a = a.data(),
          .lda = k,
          .b = b.data(),
          .ldb = k,
          .trans_b = true,
          .c = c.data(),
          .ldc = n},
         scratch);
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
