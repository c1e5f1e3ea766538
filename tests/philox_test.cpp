#include "kernels/philox.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "tests/support/alloc_counter.h"

namespace gendp::kernels {
namespace {

// Random123 kat_vectors, "philox4x32 10" lines: counter, key -> expected.
TEST(Philox, KnownAnswerVectors) {
  EXPECT_EQ(philox4x32_10({0, 0, 0, 0}, {0, 0}),
            (Philox4x32Counter{0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}));
  EXPECT_EQ(
      philox4x32_10({0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff}, {0xffffffff, 0xffffffff}),
      (Philox4x32Counter{0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}));
  EXPECT_EQ(
      philox4x32_10({0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344}, {0xa4093822, 0x299f31d0}),
      (Philox4x32Counter{0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}));
}

TEST(Philox, CounterAndKeyLayout) {
  EXPECT_EQ(philox_key(0x0123456789abcdefull), (Philox4x32Key{0x89abcdef, 0x01234567}));
  EXPECT_EQ(philox_counter(0x1111222233334444ull, 0x5555666677778888ull),
            (Philox4x32Counter{0x77778888, 0x55556666, 0x33334444, 0x11112222}));
  // uint32 element e of (seed, stream) is word e % 4 of block e / 4.
  std::vector<std::uint32_t> words(12);
  philox_uint32(7, 3, 0, words);
  for (std::uint64_t b = 0; b < 3; ++b) {
    const auto block = philox4x32_10(philox_counter(3, b), philox_key(7));
    for (int j = 0; j < 4; ++j) EXPECT_EQ(words[4 * b + j], block[j]);
  }
}

TEST(Philox, ElementsDoNotDependOnCallOrderOrSplit) {
  std::vector<std::uint32_t> all(103);
  philox_uint32(42, 17, 5, all);
  std::vector<std::uint32_t> piece(1);
  for (int i = 102; i >= 0; i -= 7) {  // backwards, one at a time
    philox_uint32(42, 17, 5 + i, piece);
    EXPECT_EQ(piece[0], all[i]) << i;
  }
  std::vector<float> zall(203), zpart(203);
  philox_normal(42, 17, 9, zall);
  // Pieces of awkward sizes in reverse order, with both paths.
  std::size_t cuts[] = {0, 3, 4, 70, 133, 134, 203};
  for (int c = 5; c >= 0; --c) {
    std::span<float> s(zpart.data() + cuts[c], cuts[c + 1] - cuts[c]);
    if (c % 2) {
      philox_normal(42, 17, 9 + cuts[c], s);
    } else {
      philox_normal_ref(42, 17, 9 + cuts[c], s);
    }
  }
  for (int i = 0; i < 203; ++i)
    EXPECT_EQ(std::bit_cast<std::uint32_t>(zall[i]), std::bit_cast<std::uint32_t>(zpart[i])) << i;
  // Another stream (diffusion step) or seed gives different numbers.
  std::vector<std::uint32_t> other(103);
  philox_uint32(42, 18, 5, other);
  int same = 0;
  for (int i = 0; i < 103; ++i) same += other[i] == all[i];
  EXPECT_LT(same, 3);
  philox_uint32(43, 17, 5, other);
  same = 0;
  for (int i = 0; i < 103; ++i) same += other[i] == all[i];
  EXPECT_LT(same, 3);
}

TEST(Philox, SimdNormalsMatchReferenceBitForBit) {
  for (std::uint64_t offset : {0ull, 1ull, 2ull, 3ull, 61ull, ~0ull - 100}) {
    for (std::size_t n : {0u, 1u, 3u, 5u, 63u, 64u, 65u, 200u, 1000u}) {
      std::vector<float> a(n), b(n);
      philox_normal_ref(2024, 99, offset, a);
      philox_normal(2024, 99, offset, b);
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(std::bit_cast<std::uint32_t>(a[i]), std::bit_cast<std::uint32_t>(b[i]))
            << "offset=" << offset << " n=" << n << " i=" << i;
      }
    }
  }
}

// The polynomial ln / sin / cos against libm in double, on the same uint32 words.
TEST(Philox, NormalsAreBoxMullerOfTheWords) {
  const std::size_t n = 4096;
  std::vector<std::uint32_t> w(n);
  std::vector<float> z(n);
  philox_uint32(5, 6, 0, w);
  philox_normal(5, 6, 0, z);
  double worst = 0.0;
  for (std::size_t i = 0; i < n; i += 2) {
    const double u = ((w[i] >> 8) + 1.0) * std::ldexp(1.0, -24);
    const double angle = 2.0 * std::numbers::pi * (w[i + 1] >> 8) * std::ldexp(1.0, -24);
    const double r = std::sqrt(-2.0 * std::log(u));
    worst = std::fmax(worst, std::fabs(z[i] - r * std::cos(angle)));
    worst = std::fmax(worst, std::fabs(z[i + 1] - r * std::sin(angle)));
  }
  EXPECT_LT(worst, 2e-6);  // a few float ulp at |z| <= 5.8
  RecordProperty("worst_abs_error_vs_libm_double", std::to_string(worst * 1e6) + "e-6");
}

// Golden bits of the documented formulation (produced by philox_normal_ref; identical on
// x86-64 AVX-512/AVX2 and on aarch64 NEON under qemu). A change here changes every noise
// sample the pipeline draws.
TEST(Philox, NormalsGoldenBits) {
  std::vector<float> z(8);
  philox_normal(0, 0, 0, z);
  const std::uint32_t want[8] = {0x3f7dbb2f, 0xbf6cb6b3, 0xbf1e1ba1, 0xbef6d1a9,
                                 0xbe1d534f, 0x3e392a6b, 0x3f54ec98, 0x3e4a2d9a};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(std::bit_cast<std::uint32_t>(z[i]), want[i]) << i;
  EXPECT_NEAR(z[0], 0.991137445, 1e-9);
  // FNV-1a (64-bit) over the little-endian bytes of 65536 normals.
  std::vector<float> big(1 << 16);
  philox_normal(20240607, 42, 1000, big);
  std::uint64_t h = 1469598103934665603ull;
  for (float v : big) {
    const std::uint32_t bits = std::bit_cast<std::uint32_t>(v);
    for (int k = 0; k < 4; ++k) {
      h ^= (bits >> (8 * k)) & 0xffu;
      h *= 1099511628211ull;
    }
  }
  EXPECT_EQ(h, 0xcaae31c3d2986344ull);
}

TEST(Philox, NormalMoments) {
  const std::size_t n = 1 << 20;
  std::vector<float> z(n);
  philox_normal(123456789, 0, 0, z);
  double m1 = 0, m2 = 0, m3 = 0, m4 = 0, max_abs = 0;
  for (float v : z) {
    const double d = v;
    m1 += d;
    m2 += d * d;
    m3 += d * d * d;
    m4 += d * d * d * d;
    max_abs = std::fmax(max_abs, std::fabs(d));
  }
  m1 /= n;
  m2 /= n;
  m3 /= n;
  m4 /= n;
  // Standard errors for N = 2^20: mean 1e-3, E[z^2] 1.4e-3, E[z^3] 3.8e-3, E[z^4] 9.4e-3.
  // Bounds at ~5 standard errors.
  EXPECT_NEAR(m1, 0.0, 5e-3);
  EXPECT_NEAR(m2, 1.0, 7e-3);
  EXPECT_NEAR(m3, 0.0, 2e-2);
  EXPECT_NEAR(m4, 3.0, 5e-2);
  EXPECT_LE(max_abs, std::sqrt(2.0 * 24.0 * std::numbers::ln2) + 1e-5);
  // Fraction within one sigma: erf(1/sqrt 2) = 0.682689.
  std::size_t inside = 0;
  for (float v : z) inside += std::fabs(v) < 1.0f;
  EXPECT_NEAR(static_cast<double>(inside) / n, 0.682689, 2.5e-3);
}

TEST(Philox, NoiseLoopAllocatesNothing) {
  std::vector<float> z(320);
  test::AllocCounter counter;
  for (std::uint64_t step = 0; step < 100; ++step) philox_normal(1, step, 0, z);
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_TRUE(std::isfinite(z[0]));
}

}  // namespace
}  // namespace gendp::kernels
