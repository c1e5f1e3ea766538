#include "kernels/half_float.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "tests/support/alloc_counter.h"

namespace gendp::kernels {
namespace {

std::uint32_t bits(float f) {
  return std::bit_cast<std::uint32_t>(f);
}

// The value of a binary16 pattern, computed independently in double.
double f16_value(std::uint16_t h) {
  const int sign = (h & 0x8000) ? -1 : 1;
  const int exp = (h >> 10) & 0x1f;
  const int mant = h & 0x3ff;
  if (exp == 0) return sign * std::ldexp(mant, -24);
  if (exp == 31) return mant ? std::numeric_limits<double>::quiet_NaN() : sign * HUGE_VAL;
  return sign * std::ldexp(1024 + mant, exp - 25);
}

TEST(HalfFloat, F16KnownValues) {
  EXPECT_EQ(f16_to_f32_scalar(0x3c00), 1.0f);
  EXPECT_EQ(f16_to_f32_scalar(0xc100), -2.5f);
  EXPECT_EQ(f16_to_f32_scalar(0x7bff), 65504.0f);
  EXPECT_EQ(f16_to_f32_scalar(0xfbff), -65504.0f);
  EXPECT_EQ(f16_to_f32_scalar(0x0001), std::ldexp(1.0f, -24));     // smallest subnormal
  EXPECT_EQ(f16_to_f32_scalar(0x03ff), std::ldexp(1023.0f, -24));  // largest subnormal
  EXPECT_EQ(f16_to_f32_scalar(0x0400), std::ldexp(1.0f, -14));     // smallest normal
  EXPECT_EQ(f16_to_f32_scalar(0x3555), 0.333251953125f);
  EXPECT_EQ(bits(f16_to_f32_scalar(0x0000)), 0u);
  EXPECT_EQ(bits(f16_to_f32_scalar(0x8000)), 0x80000000u);  // -0 keeps its sign
  EXPECT_EQ(f16_to_f32_scalar(0x7c00), std::numeric_limits<float>::infinity());
  EXPECT_EQ(f16_to_f32_scalar(0xfc00), -std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::isnan(f16_to_f32_scalar(0x7e00)));
  EXPECT_TRUE(std::isnan(f16_to_f32_scalar(0x7c01)));  // signalling in, quiet out
  EXPECT_EQ(bits(f16_to_f32_scalar(0x7c01)), 0x7fc02000u);
  EXPECT_EQ(bits(f16_to_f32_scalar(0xfe00)), 0xffc00000u);

  EXPECT_EQ(f32_to_f16_scalar(1.0f), 0x3c00);
  EXPECT_EQ(f32_to_f16_scalar(-2.5f), 0xc100);
  EXPECT_EQ(f32_to_f16_scalar(65504.0f), 0x7bff);
  EXPECT_EQ(f32_to_f16_scalar(65519.99f), 0x7bff);
  EXPECT_EQ(f32_to_f16_scalar(65520.0f), 0x7c00);  // the midpoint ties to even: inf
  EXPECT_EQ(f32_to_f16_scalar(1e10f), 0x7c00);
  EXPECT_EQ(f32_to_f16_scalar(-std::numeric_limits<float>::infinity()), 0xfc00);
  EXPECT_EQ(f32_to_f16_scalar(std::ldexp(1.0f, -24)), 0x0001);
  EXPECT_EQ(f32_to_f16_scalar(std::ldexp(1.0f, -25)), 0x0000);  // tie -> even (0)
  EXPECT_EQ(f32_to_f16_scalar(std::ldexp(1.5f, -25)), 0x0001);
  EXPECT_EQ(f32_to_f16_scalar(std::ldexp(3.0f, -25)), 0x0002);  // 1.5 ulp ties to 2
  EXPECT_EQ(f32_to_f16_scalar(-0.0f), 0x8000);
  EXPECT_EQ(f32_to_f16_scalar(std::numeric_limits<float>::quiet_NaN()) & 0x7e00, 0x7e00);
  EXPECT_EQ(f32_to_f16_scalar(std::bit_cast<float>(0x7f800001u)) & 0x7e00, 0x7e00);  // sNaN
}

TEST(HalfFloat, Bf16KnownValues) {
  EXPECT_EQ(bf16_to_f32_scalar(0x3f80), 1.0f);
  EXPECT_EQ(bf16_to_f32_scalar(0xc020), -2.5f);
  EXPECT_EQ(bf16_to_f32_scalar(0x7f7f), 3.38953139e38f);
  EXPECT_EQ(bf16_to_f32_scalar(0x0001), std::ldexp(1.0f, -133));  // smallest subnormal
  EXPECT_EQ(bf16_to_f32_scalar(0x7f80), std::numeric_limits<float>::infinity());
  EXPECT_EQ(bf16_to_f32_scalar(0xff80), -std::numeric_limits<float>::infinity());
  EXPECT_EQ(bits(bf16_to_f32_scalar(0x8000)), 0x80000000u);
  EXPECT_EQ(bits(bf16_to_f32_scalar(0x7fc0)), 0x7fc00000u);
  EXPECT_EQ(bits(bf16_to_f32_scalar(0x7f81)), 0x7fc10000u);  // signalling in, quiet out

  EXPECT_EQ(f32_to_bf16_scalar(1.0f), 0x3f80);
  EXPECT_EQ(f32_to_bf16_scalar(-2.5f), 0xc020);
  EXPECT_EQ(f32_to_bf16_scalar(std::bit_cast<float>(0x3f808000u)), 0x3f80);  // tie -> even
  EXPECT_EQ(f32_to_bf16_scalar(std::bit_cast<float>(0x3f818000u)), 0x3f82);  // tie -> even
  EXPECT_EQ(f32_to_bf16_scalar(std::bit_cast<float>(0x3f808001u)), 0x3f81);
  EXPECT_EQ(f32_to_bf16_scalar(std::numeric_limits<float>::max()), 0x7f80);  // rounds to inf
  EXPECT_EQ(f32_to_bf16_scalar(-std::numeric_limits<float>::max()), 0xff80);
  EXPECT_EQ(f32_to_bf16_scalar(std::bit_cast<float>(0x7f800001u)) & 0x7fc0, 0x7fc0);
  EXPECT_EQ(f32_to_bf16_scalar(std::bit_cast<float>(0xff800001u)) & 0xffc0, 0xffc0);
}

TEST(HalfFloat, EveryF16PatternMatchesIndependentValue) {
  for (std::uint32_t h = 0; h < 65536; ++h) {
    const auto p = static_cast<std::uint16_t>(h);
    const float f = f16_to_f32_scalar(p);
    const double want = f16_value(p);
    if (std::isnan(want)) {
      ASSERT_TRUE(std::isnan(f)) << h;
      ASSERT_EQ(bits(f) >> 31, h >> 15) << h;
      ASSERT_NE(bits(f) & 0x00400000u, 0u) << h;  // quiet
    } else {
      ASSERT_EQ(static_cast<double>(f), want) << h;
      ASSERT_EQ(std::signbit(f), (h & 0x8000) != 0) << h;
      ASSERT_EQ(f32_to_f16_scalar(f), p) << h;  // exact round trip
    }
  }
}

TEST(HalfFloat, EveryBf16PatternRoundTrips) {
  for (std::uint32_t b = 0; b < 65536; ++b) {
    const auto p = static_cast<std::uint16_t>(b);
    const float f = bf16_to_f32_scalar(p);
    if ((b & 0x7fff) > 0x7f80) {
      ASSERT_TRUE(std::isnan(f)) << b;
      ASSERT_EQ(bits(f), (b << 16) | 0x00400000u) << b;
    } else {
      ASSERT_EQ(bits(f), b << 16) << b;
      ASSERT_EQ(f32_to_bf16_scalar(f), p) << b;
    }
  }
}

TEST(HalfFloat, OptimisedDecodersAreBitIdenticalForEveryPattern) {
  std::vector<std::uint16_t> all(65536);
  for (std::uint32_t i = 0; i < 65536; ++i) all[i] = static_cast<std::uint16_t>(i);
  std::vector<float> ref(all.size()), opt(all.size());
  f16_to_f32_ref(all.data(), ref.data(), all.size());
  f16_to_f32(all.data(), opt.data(), all.size());
  for (std::size_t i = 0; i < all.size(); ++i) ASSERT_EQ(bits(ref[i]), bits(opt[i])) << i;
  // One at a time: the tail loop (the whole path where F16C is not built in).
  for (std::size_t i = 0; i < all.size(); ++i) f16_to_f32(&all[i], &opt[i], 1);
  for (std::size_t i = 0; i < all.size(); ++i) ASSERT_EQ(bits(ref[i]), bits(opt[i])) << i;
  bf16_to_f32_ref(all.data(), ref.data(), all.size());
  bf16_to_f32(all.data(), opt.data(), all.size());
  for (std::size_t i = 0; i < all.size(); ++i) ASSERT_EQ(bits(ref[i]), bits(opt[i])) << i;
}

TEST(HalfFloat, UnalignedSourcesAndOddLengths) {
  std::mt19937 rng(11);
  std::vector<unsigned char> raw(2 * 64 + 8 * 64 + 1);
  for (auto& b : raw) b = static_cast<unsigned char>(rng());
  for (std::size_t n = 0; n <= 40; ++n) {
    for (std::size_t off = 0; off < 3; ++off) {
      std::vector<float> a(n + 1, -7.0f), b(n + 1, -7.0f);
      f16_to_f32_ref(raw.data() + off, a.data(), n);
      f16_to_f32(raw.data() + off, b.data(), n);
      ASSERT_EQ(std::memcmp(a.data(), b.data(), (n + 1) * sizeof(float)), 0) << n << " " << off;
      bf16_to_f32_ref(raw.data() + off, a.data(), n);
      bf16_to_f32(raw.data() + off, b.data(), n);
      ASSERT_EQ(std::memcmp(a.data(), b.data(), (n + 1) * sizeof(float)), 0) << n << " " << off;
      EXPECT_EQ(bits(a[n]), bits(-7.0f));  // nothing written past n
      f64_to_f32(raw.data() + off, a.data(), n);
      for (std::size_t i = 0; i < n; ++i) {
        double d;
        std::memcpy(&d, raw.data() + off + 8 * i, 8);
        ASSERT_EQ(bits(a[i]), bits(f64_to_f32_scalar(d)));
      }
      f32_copy(raw.data() + off, a.data(), n);
      ASSERT_EQ(n == 0 || std::memcmp(a.data(), raw.data() + off, 4 * n) == 0, true);
    }
  }
}

// Nearest-even F16 of x by search over all finite halves (independent of the encoder).
std::uint16_t f16_nearest_by_search(float x, const std::vector<double>& positives) {
  const std::uint16_t sign = std::signbit(x) ? 0x8000 : 0;
  const double a = std::fabs(static_cast<double>(x));
  if (a >= 65520.0) return sign | 0x7c00;
  const auto it = std::lower_bound(positives.begin(), positives.end(), a);
  if (it == positives.end()) return sign | 0x7bff;  // (65504, 65520)
  const auto hi = static_cast<std::uint16_t>(it - positives.begin());
  if (*it == a) return sign | hi;
  const auto lo = static_cast<std::uint16_t>(hi - 1);
  const double dlo = a - positives[lo];
  const double dhi = positives[hi] - a;
  if (dlo < dhi) return sign | lo;
  if (dhi < dlo) return sign | hi;
  return sign | ((lo & 1) ? hi : lo);
}

TEST(HalfFloat, F32ToF16RoundsToNearestEven) {
  std::vector<double> positives(0x7c00);  // every finite non-negative half, ascending
  for (std::uint32_t h = 0; h < 0x7c00; ++h)
    positives[h] = f16_value(static_cast<std::uint16_t>(h));
  std::vector<float> xs;
  for (std::uint32_t h = 0; h + 1 < 0x7c00; ++h) {  // every midpoint and its float neighbours
    const auto mid = static_cast<float>((positives[h] + positives[h + 1]) / 2);
    xs.push_back(mid);
    xs.push_back(std::nextafter(mid, 0.0f));
    xs.push_back(std::nextafter(mid, 1e9f));
  }
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::uint32_t> any_finite(0, 0x7f7fffffu);
  for (int i = 0; i < 200000; ++i) xs.push_back(std::bit_cast<float>(any_finite(rng)));
  std::uniform_int_distribution<std::uint32_t> half_range(0x33000000u, 0x47800000u);
  for (int i = 0; i < 200000; ++i) xs.push_back(std::bit_cast<float>(half_range(rng)));
  for (float x : xs) {
    ASSERT_EQ(f32_to_f16_scalar(x), f16_nearest_by_search(x, positives)) << x;
    ASSERT_EQ(f32_to_f16_scalar(-x), f16_nearest_by_search(-x, positives)) << x;
  }
}

TEST(HalfFloat, F32ToBf16RoundsToNearestEven) {
  std::mt19937 rng(6);
  for (int i = 0; i < 300000; ++i) {
    const float x = std::bit_cast<float>(static_cast<std::uint32_t>(rng()));
    if (std::isnan(x)) continue;
    const std::uint32_t b = bits(x);
    const std::uint32_t lo = b & 0xffff0000u;
    const double vlo = std::bit_cast<float>(lo);
    const double vx = x;
    const std::uint32_t rem = b & 0xffffu;
    std::uint16_t want;
    if (rem == 0) {
      want = static_cast<std::uint16_t>(lo >> 16);
    } else {
      // the next bf16 away from zero; its value may be inf (exponent carry), fine in double
      const std::uint32_t hi = lo + 0x10000u;
      const double vhi = ((hi & 0x7f800000u) == 0x7f800000u && (hi & 0x007fffffu) == 0)
                             ? std::copysign(std::ldexp(1.0, 128), vx)
                             : static_cast<double>(std::bit_cast<float>(hi));
      const double dlo = std::fabs(vx - vlo);
      const double dhi = std::fabs(vhi - vx);
      const bool up = dhi < dlo || (dhi == dlo && ((lo >> 16) & 1u));
      want = static_cast<std::uint16_t>((up ? hi : lo) >> 16);
    }
    ASSERT_EQ(f32_to_bf16_scalar(x), want) << std::hex << b;
  }
}

TEST(HalfFloat, F64ToF32RoundsToNearestEven) {
  EXPECT_EQ(f64_to_f32_scalar(1.0), 1.0f);
  EXPECT_EQ(f64_to_f32_scalar(-2.5), -2.5f);
  EXPECT_EQ(f64_to_f32_scalar(0.1), 0.1f);
  const double fmax = std::numeric_limits<float>::max();
  EXPECT_EQ(f64_to_f32_scalar(fmax), std::numeric_limits<float>::max());
  // FLT_MAX = 2^128 - 2^104; the midpoint to 2^128 is 2^128 - 2^103.
  EXPECT_EQ(f64_to_f32_scalar(std::ldexp(1.0, 128) - std::ldexp(1.0, 103) - std::ldexp(1.0, 75)),
            std::numeric_limits<float>::max());
  EXPECT_EQ(f64_to_f32_scalar(std::ldexp(1.0, 128) - std::ldexp(1.0, 103)),
            std::numeric_limits<float>::infinity());  // the midpoint ties to even: inf
  EXPECT_EQ(f64_to_f32_scalar(-1e300), -std::numeric_limits<float>::infinity());
  EXPECT_EQ(f64_to_f32_scalar(HUGE_VAL), std::numeric_limits<float>::infinity());
  EXPECT_EQ(bits(f64_to_f32_scalar(-0.0)), 0x80000000u);
  EXPECT_EQ(bits(f64_to_f32_scalar(std::ldexp(1.0, -150))), 0u);  // tie -> 0
  EXPECT_EQ(f64_to_f32_scalar(std::ldexp(1.0, -149)), std::ldexp(1.0f, -149));
  EXPECT_EQ(f64_to_f32_scalar(std::ldexp(1.0000001, -150)), std::ldexp(1.0f, -149));
  EXPECT_EQ(f64_to_f32_scalar(std::ldexp(3.0, -150)), std::ldexp(1.0f, -148));  // tie -> even
  EXPECT_EQ(bits(f64_to_f32_scalar(-std::numeric_limits<double>::denorm_min())), 0x80000000u);
  EXPECT_TRUE(std::isnan(f64_to_f32_scalar(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(f64_to_f32_scalar(std::bit_cast<double>(0xfff0000000000001ull))));
  EXPECT_TRUE(std::signbit(f64_to_f32_scalar(std::bit_cast<double>(0xfff0000000000001ull))));
  // Against the hardware conversion (round to nearest even by default) wherever that is
  // defined behaviour: |d| <= FLT_MAX.
  std::mt19937_64 rng(8);
  std::uniform_int_distribution<std::uint64_t> exp(1023 - 160, 1023 + 128);
  for (int i = 0; i < 300000; ++i) {
    const std::uint64_t b = (rng() & 0x800fffffffffffffull) | (exp(rng) << 52);
    const double d = std::bit_cast<double>(b);
    if (std::fabs(d) > fmax) {
      ASSERT_EQ(std::fabs(f64_to_f32_scalar(d)) >= std::numeric_limits<float>::max(), true);
      continue;
    }
    ASSERT_EQ(bits(f64_to_f32_scalar(d)), bits(static_cast<float>(d))) << std::hex << b;
  }
}

TEST(HalfFloat, EncodersRoundTripBulk) {
  std::mt19937 rng(9);
  std::vector<float> x(37);
  for (auto& v : x) v = std::uniform_real_distribution<float>(-100.0f, 100.0f)(rng);
  std::vector<unsigned char> buf(2 * x.size() + 1);
  std::vector<float> y(x.size());
  f32_to_f16(x.data(), buf.data() + 1, x.size());
  f16_to_f32(buf.data() + 1, y.data(), x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(y[i], f16_to_f32_scalar(f32_to_f16_scalar(x[i])));
    EXPECT_NEAR(y[i], x[i], std::fabs(x[i]) * 1e-3);
  }
  f32_to_bf16(x.data(), buf.data() + 1, x.size());
  bf16_to_f32(buf.data() + 1, y.data(), x.size());
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(y[i], x[i], std::fabs(x[i]) * 8e-3);
}

TEST(HalfFloat, ConversionsAllocateNothing) {
  std::vector<std::uint16_t> h(1000, 0x3c00);
  std::vector<double> d(1000, 0.5);
  std::vector<float> out(1000);
  test::AllocCounter counter;
  for (int rep = 0; rep < 50; ++rep) {
    f16_to_f32(h.data(), out.data(), out.size());
    bf16_to_f32(h.data(), out.data(), out.size());
    f64_to_f32(d.data(), out.data(), out.size());
    f32_to_f16(out.data(), h.data(), out.size());
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(out[0], 0.5f);
}

}  // namespace
}  // namespace gendp::kernels
