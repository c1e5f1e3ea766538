#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "kernels/backproject.h"
#include "kernels/bilinear_sample.h"
#include "kernels/project_points.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/test_geometry.h"

namespace gendp::kernels {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct Projected {
  explicit Projected(std::size_t n) : u(n), v(n), z(n), d(n) {}
  ProjectedPoints view() { return {u.data(), v.data(), z.data(), d.data()}; }
  std::vector<float> u, v, z, d;
};

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

TEST(ProjectPoints, InvertsBackProjection) {
  std::mt19937 rng(11);
  const int w = 40, h = 30;
  BackprojectParams bp;
  bp.width = w;
  bp.height = h;
  bp.intrinsics = test::random_intrinsics(rng, w, h);
  bp.cam_to_world = test::random_pose(rng);
  bp.workspace = Box3{{-10, -10, -10}, {10, 10, 10}};
  std::vector<std::uint16_t> depth(w * h);
  for (auto& d : depth) d = static_cast<std::uint16_t>(300 + rng() % 1500);
  std::vector<float> x(w * h), y(w * h), z(w * h);
  std::vector<std::uint8_t> valid(w * h);
  backproject_ref(bp, depth.data(), x.data(), y.data(), z.data(), valid.data());
  ViewProjection view{w, h, bp.intrinsics, test::inverse(bp.cam_to_world), 0.001f};
  Projected out(w * h);
  project_points(view, depth.data(), PointsView{x.data(), y.data(), z.data(), w * h}, out.view());
  for (int i = 0; i < w * h; ++i) {
    ASSERT_EQ(valid[i], 1);
    EXPECT_NEAR(out.u[i], static_cast<float>(i % w), 2e-3f);
    EXPECT_NEAR(out.v[i], static_cast<float>(i / w), 2e-3f);
    EXPECT_NEAR(out.z[i], depth[i] * 0.001f, 1e-5f);
    EXPECT_EQ(out.d[i], depth[i] * 0.001f);  // the nearest pixel is the source pixel
  }
}

TEST(ProjectPoints, EdgeCasesHaveDocumentedResults) {
  // Identity camera 10×10, f = 10, c = (5, 5); depth 1 m everywhere except pixel (5, 5).
  std::vector<std::uint16_t> depth(100, 1000);
  depth[5 * 10 + 5] = 0;
  ViewProjection view{10, 10, {10, 10, 5, 5}, Pose{}, 0.001f};
  const float inf = std::numeric_limits<float>::infinity();
  //                    in view  behind  on plane  outside  no reading  NaN   inf
  std::vector<float> x = {0.2f, 0.0f, 0.0f, 1.0f, 0.0f, kNaN, inf};
  std::vector<float> y = {0.1f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  std::vector<float> z = {1.0f, -1.0f, 0.0f, 1.0f, 2.0f, 1.0f, 1.0f};
  for (bool simd : {false, true}) {
    Projected o(x.size());
    const PointsView pts{x.data(), y.data(), z.data(), static_cast<std::int64_t>(x.size())};
    simd ? project_points(view, depth.data(), pts, o.view())
         : project_points_ref(view, depth.data(), pts, o.view());
    EXPECT_FLOAT_EQ(o.u[0], 7.0f);
    EXPECT_FLOAT_EQ(o.v[0], 6.0f);
    EXPECT_FLOAT_EQ(o.d[0], 1.0f);
    EXPECT_TRUE(std::isnan(o.u[1]) && std::isnan(o.v[1]));
    EXPECT_EQ(o.d[1], 0.0f);
    EXPECT_EQ(o.z[1], -1.0f);
    EXPECT_TRUE(std::isnan(o.u[2]));
    EXPECT_EQ(o.d[2], 0.0f);
    EXPECT_FLOAT_EQ(o.u[3], 15.0f);  // projects, but outside the image
    EXPECT_EQ(o.d[3], 0.0f);
    EXPECT_FLOAT_EQ(o.u[4], 5.0f);  // pixel (5, 5) has no reading
    EXPECT_EQ(o.d[4], 0.0f);
    EXPECT_TRUE(std::isnan(o.u[5]));
    EXPECT_EQ(o.d[5], 0.0f);
    EXPECT_EQ(o.d[6], 0.0f);
  }
  // Pixel boundaries: u = 9.49 rounds to column 9 (inside), u = 9.5 to column 10 (outside).
  std::vector<float> bx = {0.449f, 0.451f}, by = {0.0f, 0.0f}, bz = {1.0f, 1.0f};
  Projected o(2);
  project_points(view, depth.data(), PointsView{bx.data(), by.data(), bz.data(), 2}, o.view());
  EXPECT_EQ(o.d[0], 1.0f);
  EXPECT_EQ(o.d[1], 0.0f);
}

TEST(ProjectPoints, SimdIsBitIdenticalToReference) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> coord(-1.0f, 1.0f);
  for (int n : {0, 1, 7, 15, 16, 17, 33, 1000}) {
    const int w = 64, h = 48;
    ViewProjection view{w, h, test::random_intrinsics(rng, w, h), test::random_pose(rng, 0.2f)};
    std::vector<std::uint16_t> depth(w * h);
    for (auto& d : depth) d = static_cast<std::uint16_t>(rng() % 4 ? rng() % 3000 : 0);
    std::vector<float> x(n), y(n), z(n);
    for (int i = 0; i < n; ++i) {
      x[i] = coord(rng);
      y[i] = coord(rng);
      z[i] = coord(rng);
      if (i % 29 == 3) x[i] = kNaN;
    }
    Projected a(n), b(n);
    const PointsView pts{x.data(), y.data(), z.data(), n};
    project_points_ref(view, depth.data(), pts, a.view());
    project_points(view, depth.data(), pts, b.view());
    EXPECT_TRUE(same_bits(a.u, b.u) && same_bits(a.v, b.v) && same_bits(a.z, b.z) &&
                same_bits(a.d, b.d))
        << n;
  }
}

TEST(SampleBilinear, HandComputedAlignCorners) {
  // 2×2 grid, 2 channels; channel 1 = 10 × channel 0. Image 3×3 maps onto it with
  // gx = u * (2 - 1) / (3 - 1) = u / 2.
  const std::vector<float> data = {0, 0, 1, 10, 2, 20, 3, 30};  // (y, x, c)
  const FeatureGridView g{data.data(), 2, 2, 2};
  const std::vector<float> u = {0.0f, 2.0f, 1.0f, -1.0f, 2.5f, -3.0f, kNaN, 0.0f};
  const std::vector<float> v = {0.0f, 2.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f};
  for (bool simd : {false, true}) {
    std::vector<float> out(u.size() * 2, -1.0f);
    simd ? sample_bilinear(g, 3, 3, u.data(), v.data(), 8, out.data())
         : sample_bilinear_ref(g, 3, 3, u.data(), v.data(), 8, out.data());
    EXPECT_FLOAT_EQ(out[0], 0.0f);   // corner (0, 0)
    EXPECT_FLOAT_EQ(out[2], 3.0f);   // corner (w-1, h-1) exactly
    EXPECT_FLOAT_EQ(out[4], 1.5f);   // centre: mean of the four
    EXPECT_FLOAT_EQ(out[5], 15.0f);  // second channel
    EXPECT_FLOAT_EQ(out[6], 0.0f);   // gx = -0.5: half of cell (0, 0) = 0 -> 0
    EXPECT_FLOAT_EQ(out[8], 0.75f);  // gx = 1.25: 0.75 of cell (1, 0) = 1, rest outside
    EXPECT_FLOAT_EQ(out[10], 0.0f);  // fully outside
    EXPECT_FLOAT_EQ(out[12], 0.0f);  // NaN
    EXPECT_FLOAT_EQ(out[14], 1.0f);  // (0, 0.5): mean of 0 and 2
  }
}

TEST(SampleBilinear, SimdIsBitIdenticalToReference) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<float> val(-1.0f, 1.0f);
  for (int c : {1, 3, 7, 16, 17, 33, 384}) {
    const int gh = 24, gw = 32, W = 320, H = 240;
    std::vector<float> data(gh * gw * c);
    for (auto& f : data) f = val(rng);
    const FeatureGridView g{data.data(), gh, gw, c};
    const int m = 257;
    std::uniform_real_distribution<float> pu(-20.0f, W + 20.0f), pv(-20.0f, H + 20.0f);
    std::vector<float> u(m), v(m);
    for (int i = 0; i < m; ++i) {
      u[i] = pu(rng);
      v[i] = pv(rng);
    }
    u[5] = kNaN;
    std::vector<float> a(m * c), b(m * c);
    sample_bilinear_ref(g, W, H, u.data(), v.data(), m, a.data());
    sample_bilinear(g, W, H, u.data(), v.data(), m, b.data());
    EXPECT_TRUE(same_bits(a, b)) << c;
  }
}

TEST(ProjectSample, NoHeapAllocation) {
  std::mt19937 rng(14);
  const int w = 320, h = 240, n = 4000, c = 64;
  ViewProjection view{w, h, test::random_intrinsics(rng, w, h), test::random_pose(rng, 0.2f)};
  std::vector<std::uint16_t> depth(w * h, 800);
  std::vector<float> x(n, 0.1f), y(n, 0.2f), z(n, 0.3f), feat(24 * 32 * c, 1.0f), out(n * c);
  Projected o(n);
  const FeatureGridView g{feat.data(), 24, 32, c};
  test::AllocCounter counter;
  for (int i = 0; i < 20; ++i) {
    project_points(view, depth.data(), PointsView{x.data(), y.data(), z.data(), n}, o.view());
    sample_bilinear(g, w, h, o.u.data(), o.v.data(), n, out.data());
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
