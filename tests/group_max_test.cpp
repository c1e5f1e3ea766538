#include "kernels/group_max.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "tests/support/alloc_counter.h"

namespace gendp::kernels {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(GroupMaxRef, HandComputed) {
  // C 2, G 2, S 3.
  const float x[] = {1, 5, 2, -1, -3, -2, 0, 0, 0, 7, 8, 9};
  float out[4];
  group_max_ref(2, 2, 3, x, out);
  EXPECT_EQ(out[0], 5.0f);
  EXPECT_EQ(out[1], -1.0f);
  EXPECT_EQ(out[2], 0.0f);
  EXPECT_EQ(out[3], 9.0f);
}

// max is exact, so optimised and reference agree bit for bit (zero signs aside; the random
// data has no zeros).
TEST(GroupMax, MatchesReferenceExactly) {
  std::mt19937 rng(61);
  std::uniform_real_distribution<float> dist(-100.0f, 100.0f);
  for (std::size_t c : {1u, 3u, 16u}) {
    for (std::size_t g : {1u, 7u, 33u}) {
      for (std::size_t s : {1u, 7u, 15u, 16u, 17u, 32u, 33u, 64u, 100u}) {
        std::vector<float> x(c * g * s);
        for (auto& v : x) v = dist(rng);
        std::vector<float> out(c * g), out_ref(c * g);
        group_max(c, g, s, x.data(), out.data());
        group_max_ref(c, g, s, x.data(), out_ref.data());
        ASSERT_EQ(out, out_ref) << c << " " << g << " " << s;
      }
    }
  }
}

TEST(GroupMax, EdgeCases) {
  float out[4] = {1, 1, 1, 1};
  // S == 0: -inf (the identity of max).
  group_max(2, 2, 0, nullptr, out);
  for (float v : out) EXPECT_EQ(v, -kInf);
  group_max_ref(1, 1, 0, nullptr, out);
  EXPECT_EQ(out[0], -kInf);
  group_max(0, 5, 5, nullptr, nullptr);  // no-op
  group_max(5, 0, 5, nullptr, nullptr);
  // NaN anywhere in a row -> NaN, in every path (4-row blocks, remainder rows, the scalar
  // tail, rows shorter than a batch) and at every position; other rows are unaffected.
  for (std::size_t s : {5u, 16u, 40u}) {
    for (std::size_t pos = 0; pos < s; ++pos) {
      std::vector<float> x(6 * s, 1.0f);
      x[1 * s + pos] = std::numeric_limits<float>::quiet_NaN();
      x[5 * s + pos] = std::numeric_limits<float>::quiet_NaN();
      x[2 * s + pos] = kInf;
      x[3 * s + pos] = 2.0f;
      float o[6], r[6];
      group_max(3, 2, s, x.data(), o);
      group_max_ref(3, 2, s, x.data(), r);
      for (int row : {1, 5}) {
        EXPECT_TRUE(std::isnan(o[row]) && std::isnan(r[row])) << s << " " << pos << " " << row;
      }
      const float expected[] = {1.0f, 0.0f, kInf, 2.0f, 1.0f};
      for (int row : {0, 2, 3, 4}) {
        EXPECT_EQ(o[row], expected[row]) << s << " " << pos << " " << row;
        EXPECT_EQ(r[row], expected[row]);
      }
    }
  }
  // All -inf stays -inf.
  std::vector<float> x(20, -kInf);
  group_max(1, 1, 20, x.data(), out);
  EXPECT_EQ(out[0], -kInf);
}

TEST(GroupMax, AllocatesNothing) {
  std::vector<float> x(128 * 32 * 64, 0.5f), out(128 * 64);
  test::AllocCounter counter;
  for (int i = 0; i < 50; ++i) {
    group_max(128, 32, 64, x.data(), out.data());
    group_max(128, 64, 7, x.data(), out.data());
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
