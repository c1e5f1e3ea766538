#include "kernels/ball_query.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "tests/support/alloc_counter.h"

namespace gendp::kernels {
namespace {

using test::Cloud;

struct FixedCloud {
  explicit FixedCloud(const Cloud& c) : x(c.x.size()), y(c.x.size()), z(c.x.size()) {
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      x[i] = to_ball_query_units(c.x[i]);
      y[i] = to_ball_query_units(c.y[i]);
      z[i] = to_ball_query_units(c.z[i]);
    }
  }
  FixedPointsView view() const {
    return {x.data(), y.data(), z.data(), static_cast<std::int64_t>(x.size())};
  }
  std::vector<std::int32_t> x, y, z;
};

Cloud random_cloud(std::mt19937& rng, int n, float extent) {
  std::uniform_real_distribution<float> u(-extent, extent);
  Cloud c(n);
  for (int i = 0; i < n; ++i) {
    c.x[i] = u(rng);
    c.y[i] = u(rng);
    c.z[i] = u(rng);
  }
  return c;
}

// First m points of a cloud (FPS-like centroids taken from the cloud itself).
Cloud head(const Cloud& c, int m) {
  Cloud h(m);
  for (int i = 0; i < m; ++i) {
    h.x[i] = c.x[i];
    h.y[i] = c.y[i];
    h.z[i] = c.z[i];
  }
  return h;
}

TEST(BallQuery, HandComputedBothPaddings) {
  Cloud pts(6);
  pts.x = {0.0f, 0.1f, 0.5f, 0.05f, 0.2f, -0.1f};
  Cloud cen(1);  // at the origin
  for (auto padding : {BallQueryPadding::kRepeatFirst, BallQueryPadding::kMinusOne}) {
    for (bool simd : {false, true}) {
      BallQueryParams p{0.15f, 6, padding};
      std::vector<std::int32_t> idx(6), count(1);
      simd ? ball_query(p, pts.view(), cen.view(), idx.data(), count.data())
           : ball_query_ref(p, pts.view(), cen.view(), idx.data(), count.data());
      const std::int32_t pad = padding == BallQueryPadding::kMinusOne ? -1 : 0;
      EXPECT_EQ(idx, (std::vector<std::int32_t>{0, 1, 3, 5, pad, pad}));
      EXPECT_EQ(count[0], 4);
      // nsample smaller than the number in range: the first ones in index order.
      p.nsample = 2;
      simd ? ball_query(p, pts.view(), cen.view(), idx.data(), count.data())
           : ball_query_ref(p, pts.view(), cen.view(), idx.data(), count.data());
      EXPECT_EQ(idx[0], 0);
      EXPECT_EQ(idx[1], 1);
      EXPECT_EQ(count[0], 2);
    }
  }
}

TEST(BallQuery, RadiusIsStrictAndDegenerateRadiiFindNothing) {
  Cloud pts(2);
  pts.x = {0.5f, 0.25f};  // 0.5^2 == 0.25 exactly: on the sphere, excluded
  Cloud cen(1);
  std::vector<std::int32_t> idx(3, 9);
  std::vector<std::int32_t> count(1);
  ball_query(BallQueryParams{0.5f, 3}, pts.view(), cen.view(), idx.data(), count.data());
  EXPECT_EQ(idx, (std::vector<std::int32_t>{1, 1, 1}));
  EXPECT_EQ(count[0], 1);
  for (float r : {0.0f, -1.0f, std::numeric_limits<float>::quiet_NaN()}) {
    for (auto padding : {BallQueryPadding::kRepeatFirst, BallQueryPadding::kMinusOne}) {
      ball_query(BallQueryParams{r, 3, padding}, pts.view(), cen.view(), idx.data(), count.data());
      const std::int32_t pad = padding == BallQueryPadding::kMinusOne ? -1 : 0;
      EXPECT_EQ(idx, (std::vector<std::int32_t>{pad, pad, pad})) << r;
      EXPECT_EQ(count[0], 0);
    }
  }
  // Empty cloud: same as nothing found. nsample <= 0: untouched.
  Cloud none(0);
  ball_query(BallQueryParams{1.0f, 3}, none.view(), cen.view(), idx.data(), nullptr);
  EXPECT_EQ(idx, (std::vector<std::int32_t>{0, 0, 0}));
  idx = {5, 5, 5};
  ball_query(BallQueryParams{1.0f, 0}, pts.view(), cen.view(), idx.data(), count.data());
  ball_query_ref(BallQueryParams{1.0f, -2}, pts.view(), cen.view(), idx.data(), count.data());
  EXPECT_EQ(idx, (std::vector<std::int32_t>{5, 5, 5}));
}

TEST(BallQuery, SimdMatchesReference) {
  std::mt19937 rng(41);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int n : {0, 1, 7, 16, 17, 100, 4000}) {
    Cloud pts = random_cloud(rng, n, 0.3f);
    if (n > 10) pts.x[3] = nan;
    const int m = std::min(n, 64) + 1;
    Cloud cen = random_cloud(rng, m, 0.3f);
    cen.y[0] = nan;
    for (int nsample : {1, 32, 64, 5000}) {
      for (float r : {0.04f, 0.08f, 0.3f}) {
        for (auto padding : {BallQueryPadding::kRepeatFirst, BallQueryPadding::kMinusOne}) {
          const BallQueryParams p{r, nsample, padding};
          std::vector<std::int32_t> a(m * nsample), b(m * nsample), ca(m), cb(m);
          ball_query_ref(p, pts.view(), cen.view(), a.data(), ca.data());
          ball_query(p, pts.view(), cen.view(), b.data(), cb.data());
          ASSERT_EQ(a, b) << n << " " << nsample << " " << r;
          ASSERT_EQ(ca, cb);
        }
      }
    }
  }
}

TEST(BallQuery, FixedSimdMatchesFixedReference) {
  std::mt19937 rng(42);
  for (int n : {0, 1, 15, 33, 4000}) {
    const Cloud pts = random_cloud(rng, n, 0.3f);
    const Cloud cen = random_cloud(rng, 40, 0.3f);
    const FixedCloud fp(pts), fc(cen);
    for (int nsample : {1, 32, 100}) {
      for (std::int32_t r : {640, 1280, 0, -5, 100000}) {
        const BallQueryFixedParams p{r, nsample, BallQueryPadding::kMinusOne};
        std::vector<std::int32_t> a(40 * nsample), b(40 * nsample), ca(40), cb(40);
        ball_query_fixed_ref(p, fp.view(), fc.view(), a.data(), ca.data());
        ball_query_fixed(p, fp.view(), fc.view(), b.data(), cb.data());
        ASSERT_EQ(a, b) << n << " " << nsample << " " << r;
        ASSERT_EQ(ca, cb);
      }
    }
  }
}

TEST(BallQuery, FixedAgreesWithFloatUpToQuantisation) {
  std::mt19937 rng(43);
  const int n = 2000, m = 64;
  const Cloud pts = random_cloud(rng, n, 0.2f);
  const Cloud cen = head(pts, m);
  const FixedCloud fp(pts), fc(cen);
  const float r = 0.04f;
  std::vector<std::int32_t> a(m * n), b(m * n), ca(m), cb(m);
  // nsample = n: every neighbour, so the two results compare as sets.
  ball_query(BallQueryParams{r, n, BallQueryPadding::kMinusOne}, pts.view(), cen.view(), a.data(),
             ca.data());
  ball_query_fixed(BallQueryFixedParams{640, n, BallQueryPadding::kMinusOne}, fp.view(), fc.view(),
                   b.data(), cb.data());
  int disagreements = 0;
  for (int c = 0; c < m; ++c) {
    std::vector<char> fa(n, 0), fb(n, 0);
    for (int s = 0; s < ca[c]; ++s) fa[a[c * n + s]] = 1;
    for (int s = 0; s < cb[c]; ++s) fb[b[c * n + s]] = 1;
    for (int i = 0; i < n; ++i) {
      if (fa[i] == fb[i]) continue;
      ++disagreements;
      const double d = std::sqrt(std::pow(double(pts.x[i]) - cen.x[c], 2) +
                                 std::pow(double(pts.y[i]) - cen.y[c], 2) +
                                 std::pow(double(pts.z[i]) - cen.z[c], 2));
      EXPECT_NEAR(d, r, 1e-4) << "only points on the sphere may differ";
    }
  }
  EXPECT_LE(disagreements, 2);
}

TEST(BallQuery, FixedSaturatesFarPointsAndClampsRadius) {
  std::vector<std::int32_t> x = {0, 1 << 30, -(1 << 30), 25999}, yz = {0, 0, 0, 0};
  const FixedPointsView pts{x.data(), yz.data(), yz.data(), 4};
  std::vector<std::int32_t> c0 = {0};
  const FixedPointsView cen{c0.data(), c0.data(), c0.data(), 1};
  std::vector<std::int32_t> a(4), b(4), ca(1), cb(1);
  const BallQueryFixedParams p{1 << 30, 4, BallQueryPadding::kMinusOne};  // clamped to 26000
  ball_query_fixed_ref(p, pts, cen, a.data(), ca.data());
  ball_query_fixed(p, pts, cen, b.data(), cb.data());
  EXPECT_EQ(a, (std::vector<std::int32_t>{0, 3, -1, -1}));
  EXPECT_EQ(a, b);
  EXPECT_EQ(to_ball_query_units(0.04f), 640);
  EXPECT_EQ(to_ball_query_units(1e9f), 1 << 30);
  EXPECT_EQ(to_ball_query_units(std::numeric_limits<float>::quiet_NaN()), 1 << 30);
}

TEST(BallQuery, NoHeapAllocation) {
  std::mt19937 rng(44);
  const Cloud pts = random_cloud(rng, 4000, 0.3f);
  const Cloud cen = head(pts, 512);
  const FixedCloud fp(pts), fc(cen);
  std::vector<std::int32_t> idx(512 * 32), count(512);
  test::AllocCounter counter;
  for (int i = 0; i < 10; ++i) {
    ball_query(BallQueryParams{0.04f, 32}, pts.view(), cen.view(), idx.data(), count.data());
    ball_query_fixed(BallQueryFixedParams{640, 32}, fp.view(), fc.view(), idx.data(), count.data());
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
