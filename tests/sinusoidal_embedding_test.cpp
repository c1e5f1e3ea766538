#include "kernels/sinusoidal_embedding.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/support/alloc_counter.h"

namespace gendp::kernels {
namespace {

TEST(SinusoidalEmbeddingRef, ClosedFormValues) {
  // dim 4: half 2, scale = ln(10000) / 1, freqs [1, 1e-4].
  const float t[] = {1.0f, 0.0f};
  float out[8];
  sinusoidal_embedding_ref(t, 2, 4, out);
  EXPECT_FLOAT_EQ(out[0], std::sin(1.0f));
  EXPECT_NEAR(out[1], 1e-4f, 1e-10f);  // sin(1e-4) ≈ 1e-4
  EXPECT_FLOAT_EQ(out[2], std::cos(1.0f));
  EXPECT_FLOAT_EQ(out[3], 1.0f);
  EXPECT_EQ(out[4], 0.0f);  // t = 0: sin 0, cos 1
  EXPECT_EQ(out[5], 0.0f);
  EXPECT_EQ(out[6], 1.0f);
  EXPECT_EQ(out[7], 1.0f);
  // dim 6: half 3, scale = ln(10000)/2, freqs [1, 1e-2, 1e-4]; t = 10.
  const float t10 = 10.0f;
  float o6[6];
  sinusoidal_embedding_ref(&t10, 1, 6, o6);
  EXPECT_NEAR(o6[0], std::sin(10.0), 1e-6);
  EXPECT_NEAR(o6[1], std::sin(0.1), 1e-6);
  EXPECT_NEAR(o6[2], std::sin(1e-3), 1e-7);
  EXPECT_NEAR(o6[3], std::cos(10.0), 1e-6);
  EXPECT_NEAR(o6[4], std::cos(0.1), 1e-6);
  EXPECT_NEAR(o6[5], std::cos(1e-3), 1e-7);
}

// The SIMD version uses xsimd::exp for the frequencies (~1 ulp from std::exp) and
// xsimd::sincos; a 1-ulp change of freq moves t·freq by up to ulp(t) (6e-8·t), so the
// outputs agree to |t|·2^-23 + 1e-6 (1-2 ulp of sin/cos themselves).
TEST(SinusoidalEmbedding, MatchesReference) {
  std::vector<float> t;
  for (int i = 0; i <= 100; ++i) t.push_back(static_cast<float>(i));  // DDPM/DDIM timesteps
  t.push_back(999.0f);
  t.push_back(0.37f);
  for (std::size_t dim : {2u, 3u, 4u, 7u, 16u, 17u, 33u, 64u, 100u, 128u, 256u}) {
    const std::size_t width = sinusoidal_embedding_width(dim);
    ASSERT_EQ(width, dim / 2 * 2);
    std::vector<float> out(t.size() * width + 1, -7.0f), ref(t.size() * width);
    sinusoidal_embedding(t.data(), t.size(), dim, out.data());
    sinusoidal_embedding_ref(t.data(), t.size(), dim, ref.data());
    for (std::size_t b = 0; b < t.size(); ++b) {
      for (std::size_t i = 0; i < width; ++i) {
        ASSERT_NEAR(out[b * width + i], ref[b * width + i],
                    std::fabs(t[b]) * std::ldexp(1.0f, -23) + 1e-6f)
            << "dim=" << dim << " t=" << t[b] << " i=" << i;
      }
    }
    EXPECT_EQ(out.back(), -7.0f);  // nothing written past count × width
  }
}

TEST(SinusoidalEmbedding, EdgeCases) {
  const float t[] = {3.0f};
  float out[2] = {9, 9};
  sinusoidal_embedding(t, 1, 1, out);  // half 0: no-op
  sinusoidal_embedding(t, 0, 8, out);
  EXPECT_EQ(out[0], 9.0f);
  // half 1: the single frequency is 1 (PyTorch would give NaN from inf·0).
  sinusoidal_embedding(t, 1, 2, out);
  EXPECT_FLOAT_EQ(out[0], std::sin(3.0f));
  EXPECT_FLOAT_EQ(out[1], std::cos(3.0f));
  sinusoidal_embedding_ref(t, 1, 3, out);
  EXPECT_FLOAT_EQ(out[0], std::sin(3.0f));
}

TEST(SinusoidalEmbedding, AllocatesNothing) {
  std::vector<float> t(16, 5.0f), out(16 * 256);
  test::AllocCounter counter;
  for (int i = 0; i < 500; ++i) sinusoidal_embedding(t.data(), 16, 256, out.data());
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
