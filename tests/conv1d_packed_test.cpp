#include "kernels/conv1d_packed.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "tests/support/alloc_counter.h"
#include "tests/support/test_data.h"

namespace gendp::kernels {
namespace {

using test::abs_of;
using test::random_vector;

std::vector<float> packed_of(const Conv1dShape& s, const std::vector<float>& w) {
  std::vector<float> p(conv1d_packed_weight_floats(s), -7.0f);
  conv1d_pack_weights(s, w.data(), p.data());
  return p;
}

// Same bound as conv1d_test: both sums are within γ_{CinK+1}·(Σ|w x| + |b|) of the exact value.
void expect_matches_ref(const Conv1dShape& s, std::mt19937& rng, bool with_bias) {
  const std::size_t lout = conv1d_out_length(s);
  const auto x = random_vector(s.in_channels * s.length, rng);
  const auto w = random_vector(s.out_channels * s.in_channels * s.kernel, rng);
  const auto b = random_vector(s.out_channels, rng);
  const float* bias = with_bias ? b.data() : nullptr;
  std::vector<float> y_ref(s.out_channels * lout), y(s.out_channels * lout, 99.0f),
      bound(s.out_channels * lout);
  ASSERT_TRUE(conv1d_ref(s, x.data(), w.data(), bias, y_ref.data()));
  const auto ax = abs_of(x), aw = abs_of(w), ab = abs_of(b);
  ASSERT_TRUE(conv1d_ref(s, ax.data(), aw.data(), with_bias ? ab.data() : nullptr, bound.data()));
  const auto packed = packed_of(s, w);
  std::vector<float> scratch(conv1d_packed_scratch_floats(s));
  ASSERT_TRUE(conv1d_packed(s, x.data(), packed.data(), bias, y.data(), scratch));
  const double gamma =
      2.0 * static_cast<double>(s.in_channels * s.kernel + 2) * std::ldexp(1.0, -24);
  for (std::size_t i = 0; i < y.size(); ++i) {
    ASSERT_NEAR(y[i], y_ref[i], gamma * bound[i] + 1e-30)
        << "Cin=" << s.in_channels << " Cout=" << s.out_channels << " L=" << s.length
        << " K=" << s.kernel << " stride=" << s.stride << " pad=" << s.padding << " at " << i;
  }
}

TEST(Conv1dPacked, PackingLayoutByHand) {
  // Cout = P + 1 (two panels, the second with one live lane), Cin 2, K 3.
  const std::size_t P = conv1d_packed_panel();
  const Conv1dShape s = conv1d_same_shape(2, P + 1, 4, 3);
  std::vector<float> w(s.out_channels * 6);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = static_cast<float>(i);
  const auto p = packed_of(s, w);
  ASSERT_EQ(p.size(), 2 * 6 * P);
  for (std::size_t panel = 0; panel < 2; ++panel) {
    for (std::size_t r = 0; r < 6; ++r) {
      for (std::size_t lane = 0; lane < P; ++lane) {
        const std::size_t co = panel * P + lane;
        const float want = co < s.out_channels ? static_cast<float>(co * 6 + r) : 0.0f;
        EXPECT_EQ(p[(panel * 6 + r) * P + lane], want) << panel << " " << r << " " << lane;
      }
    }
  }
}

TEST(Conv1dPacked, WorkedByHand) {
  // Cin 1, Cout 1, K 3, same padding: y[o] = b + w0·x[o-1] + w1·x[o] + w2·x[o+1].
  const Conv1dShape s = conv1d_same_shape(1, 1, 4, 3);
  const std::vector<float> x{1, 2, 3, 4}, w{1, 10, 100}, b{0.5f};
  const auto p = packed_of(s, w);
  std::vector<float> y(4), scratch(conv1d_packed_scratch_floats(s));
  ASSERT_TRUE(conv1d_packed(s, x.data(), p.data(), b.data(), y.data(), scratch));
  EXPECT_EQ(y[0], 0.5f + 10 + 200);
  EXPECT_EQ(y[1], 0.5f + 1 + 20 + 300);
  EXPECT_EQ(y[2], 0.5f + 2 + 30 + 400);
  EXPECT_EQ(y[3], 0.5f + 3 + 40);
}

TEST(Conv1dPacked, MatchesReferenceOnRuntimeShapes) {
  std::mt19937 rng(21);
  // The cpu preset's U-Net (64/128/256 at horizon 16/8/4) and the paper's widths.
  expect_matches_ref(conv1d_same_shape(10, 64, 16, 5), rng, true);
  expect_matches_ref(conv1d_same_shape(64, 64, 16, 5), rng, true);
  expect_matches_ref(conv1d_same_shape(128, 128, 8, 5), rng, true);
  expect_matches_ref(conv1d_same_shape(256, 256, 4, 5), rng, true);
  expect_matches_ref(conv1d_same_shape(512, 128, 4, 5), rng, true);
  expect_matches_ref(conv1d_downsample_shape(64, 16), rng, true);
  expect_matches_ref(conv1d_downsample_shape(128, 8), rng, true);
  expect_matches_ref(conv1x1_shape(512, 128, 4), rng, true);
  expect_matches_ref(conv1x1_shape(64, 10, 16), rng, true);
  expect_matches_ref(conv1d_same_shape(1024, 1024, 4, 5), rng, true);
}

TEST(Conv1dPacked, MatchesReferenceOnAwkwardSizes) {
  std::mt19937 rng(22);
  for (std::size_t cout : {1, 3, 15, 17, 33, 50, 97}) {
    for (std::size_t l : {1, 2, 5, 9, 13, 16, 31}) {
      expect_matches_ref(conv1d_same_shape(7, cout, l, 5), rng, cout % 2 == 1);
      expect_matches_ref({3, cout, l, 4, 3, 2}, rng, true);  // even K, stride 3, pad 2
    }
  }
}

TEST(Conv1dPacked, PanelSplitsAreBitIdentical) {
  // Any split of the panels (what the U-Net does over threads) gives the same bits.
  std::mt19937 rng(23);
  const Conv1dShape s = conv1d_same_shape(96, 200, 16, 5);
  const auto x = random_vector(96 * 16, rng), w = random_vector(200 * 96 * 5, rng),
             b = random_vector(200, rng);
  const auto p = packed_of(s, w);
  std::vector<float> scratch(conv1d_packed_scratch_floats(s)), whole(200 * 16), split(200 * 16);
  ASSERT_TRUE(conv1d_packed(s, x.data(), p.data(), b.data(), whole.data(), scratch));
  const std::size_t panels = conv1d_packed_panels(s);
  for (std::size_t cut = 0; cut <= panels; ++cut) {
    std::fill(split.begin(), split.end(), 99.0f);
    ASSERT_TRUE(conv1d_packed(s, x.data(), p.data(), b.data(), split.data(), scratch, 0, cut));
    ASSERT_TRUE(conv1d_packed(s, x.data(), p.data(), b.data(), split.data(), scratch, cut, panels));
    ASSERT_EQ(std::memcmp(whole.data(), split.data(), whole.size() * sizeof(float)), 0) << cut;
  }
  // A partial range writes only its own output channels.
  std::fill(split.begin(), split.end(), 99.0f);
  ASSERT_TRUE(conv1d_packed(s, x.data(), p.data(), b.data(), split.data(), scratch, 1, 2));
  const std::size_t P = conv1d_packed_panel();
  for (std::size_t co = 0; co < 200; ++co) {
    for (std::size_t o = 0; o < 16; ++o) {
      const bool mine = co >= P && co < std::min<std::size_t>(2 * P, 200);
      EXPECT_EQ(split[co * 16 + o], mine ? whole[co * 16 + o] : 99.0f) << co << " " << o;
    }
  }
}

TEST(Conv1dPacked, EdgeCases) {
  std::vector<float> x(64, 1.0f), w(64, 1.0f), b{2.0f, 3.0f}, y(64, 9.0f), scratch(256);
  // Invalid shapes: false, y untouched.
  EXPECT_FALSE(conv1d_packed({1, 1, 4, 0, 1, 0}, x.data(), w.data(), b.data(), y.data(), scratch));
  EXPECT_FALSE(conv1d_packed({1, 1, 4, 3, 0, 1}, x.data(), w.data(), b.data(), y.data(), scratch));
  EXPECT_EQ(y[0], 9.0f);
  // No outputs: no-op.
  EXPECT_TRUE(conv1d_packed({1, 0, 4, 3, 1, 1}, x.data(), w.data(), b.data(), y.data(), scratch));
  EXPECT_TRUE(conv1d_packed({1, 1, 1, 5, 1, 0}, x.data(), w.data(), b.data(), y.data(), scratch));
  EXPECT_EQ(y[0], 9.0f);
  // Too little scratch: false, untouched.
  const Conv1dShape s = conv1d_same_shape(4, 2, 8, 3);
  std::vector<float> small(conv1d_packed_scratch_floats(s) - 1);
  EXPECT_FALSE(conv1d_packed(s, x.data(), w.data(), b.data(), y.data(), small));
  EXPECT_EQ(y[0], 9.0f);
  // Cin == 0: y = bias, or 0 without.
  const Conv1dShape empty{0, 2, 3, 1, 1, 0};
  ASSERT_TRUE(conv1d_packed(empty, x.data(), w.data(), b.data(), y.data(), scratch));
  EXPECT_EQ(y[0], 2.0f);
  EXPECT_EQ(y[3], 3.0f);
  ASSERT_TRUE(conv1d_packed(empty, x.data(), w.data(), nullptr, y.data(), scratch));
  EXPECT_EQ(y[5], 0.0f);
}

TEST(Conv1dPacked, AllocatesNothing) {
  std::mt19937 rng(24);
  const Conv1dShape s = conv1d_same_shape(64, 64, 16, 5);
  const auto x = random_vector(64 * 16, rng), w = random_vector(64 * 64 * 5, rng),
             b = random_vector(64, rng);
  const auto p = packed_of(s, w);
  std::vector<float> scratch(conv1d_packed_scratch_floats(s)), y(64 * 16);
  test::AllocCounter counter;
  for (int i = 0; i < 100; ++i) conv1d_packed(s, x.data(), p.data(), b.data(), y.data(), scratch);
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
