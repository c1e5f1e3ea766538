#include "kernels/backproject.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "tests/support/alloc_counter.h"
#include "tests/support/test_geometry.h"

namespace gendp::kernels {
namespace {

struct Output {
  explicit Output(int n) : x(n), y(n), z(n), valid(n) {}
  std::vector<float> x, y, z;
  std::vector<std::uint8_t> valid;
};

struct FixedOutput {
  explicit FixedOutput(int n) : x(n), y(n), z(n), valid(n) {}
  std::vector<std::int32_t> x, y, z;
  std::vector<std::uint8_t> valid;
};

BackprojectParams random_params(std::mt19937& rng, int w, int h) {
  BackprojectParams p;
  p.width = w;
  p.height = h;
  p.intrinsics = test::random_intrinsics(rng, w, h);
  p.cam_to_world = test::random_pose(rng);
  p.workspace = Box3{{-0.8f, -0.8f, -0.8f}, {0.8f, 0.8f, 0.8f}};
  return p;
}

std::vector<std::uint16_t> random_depth(std::mt19937& rng, int n, int max_mm) {
  std::uniform_int_distribution<int> d(0, max_mm);
  std::vector<std::uint16_t> depth(n);
  for (auto& v : depth) v = rng() % 8 == 0 ? 0 : static_cast<std::uint16_t>(d(rng));
  return depth;
}

TEST(Backproject, HandComputedPixel) {
  BackprojectParams p;
  p.width = 4;
  p.height = 3;
  p.intrinsics = {100.0f, 200.0f, 1.0f, 1.0f};
  p.cam_to_world.t[2] = 0.5f;
  p.workspace = Box3{{-1, -1, -1}, {1, 1, 2}};
  std::vector<std::uint16_t> depth(12, 0);
  depth[1 * 4 + 3] = 1000;  // u = 3, v = 1, 1 m
  depth[2 * 4 + 0] = 500;   // u = 0, v = 2, 0.5 m
  Output o(12);
  backproject_ref(p, depth.data(), o.x.data(), o.y.data(), o.z.data(), o.valid.data());
  EXPECT_EQ(o.valid[7], 1);
  EXPECT_FLOAT_EQ(o.x[7], 0.02f);  // (3 - 1) * 1 / 100
  EXPECT_FLOAT_EQ(o.y[7], 0.0f);
  EXPECT_FLOAT_EQ(o.z[7], 1.5f);
  EXPECT_EQ(o.valid[8], 1);
  EXPECT_FLOAT_EQ(o.x[8], -0.005f);  // (0 - 1) * 0.5 / 100
  EXPECT_FLOAT_EQ(o.y[8], 0.0025f);  // (2 - 1) * 0.5 / 200
  EXPECT_FLOAT_EQ(o.z[8], 1.0f);
  int valid = 0;
  for (auto v : o.valid) valid += v;
  EXPECT_EQ(valid, 2);  // zero depth is never valid
  EXPECT_EQ(o.x[0], 0.0f);
}

TEST(Backproject, SimdIsBitIdenticalToReference) {
  std::mt19937 rng(1);
  for (int w : {1, 7, 15, 16, 17, 33, 100, 320}) {
    for (int h : {1, 3, 24}) {
      const BackprojectParams p = random_params(rng, w, h);
      const auto depth = random_depth(rng, w * h, 2500);
      Output a(w * h), b(w * h);
      backproject_ref(p, depth.data(), a.x.data(), a.y.data(), a.z.data(), a.valid.data());
      backproject(p, depth.data(), b.x.data(), b.y.data(), b.z.data(), b.valid.data());
      ASSERT_EQ(a.valid, b.valid) << w << "x" << h;
      ASSERT_EQ(0, std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(float)));
      ASSERT_EQ(0, std::memcmp(a.y.data(), b.y.data(), a.y.size() * sizeof(float)));
      ASSERT_EQ(0, std::memcmp(a.z.data(), b.z.data(), a.z.size() * sizeof(float)));
    }
  }
}

TEST(Backproject, ZeroSizeIsNoOp) {
  BackprojectParams p;
  p.width = 0;
  p.height = 5;
  float sentinel = 7.0f;
  std::uint8_t valid = 9;
  backproject(p, nullptr, &sentinel, &sentinel, &sentinel, &valid);
  backproject_ref(p, nullptr, &sentinel, &sentinel, &sentinel, &valid);
  EXPECT_EQ(sentinel, 7.0f);
  EXPECT_EQ(valid, 9);
}

TEST(Backproject, EmptyBoxAndZeroDepthGiveNoPoints) {
  std::mt19937 rng(2);
  BackprojectParams p = random_params(rng, 33, 5);
  p.workspace = Box3{{1, 1, 1}, {-1, -1, -1}};  // min > max: nothing inside
  const auto depth = random_depth(rng, 33 * 5, 2000);
  Output o(33 * 5);
  backproject(p, depth.data(), o.x.data(), o.y.data(), o.z.data(), o.valid.data());
  for (auto v : o.valid) EXPECT_EQ(v, 0);
  p = random_params(rng, 33, 5);
  std::vector<std::uint16_t> zeros(33 * 5, 0);
  backproject(p, zeros.data(), o.x.data(), o.y.data(), o.z.data(), o.valid.data());
  for (auto v : o.valid) EXPECT_EQ(v, 0);
}

// Distance of a point from the nearest face of the box (to excuse crop disagreements that
// are pure rounding).
double distance_to_box_faces(double x, double y, double z, const Box3& b) {
  double d = 1e9;
  const double c[3] = {x, y, z};
  for (int i = 0; i < 3; ++i) {
    d = std::min(d, std::abs(c[i] - b.min[i]));
    d = std::min(d, std::abs(c[i] - b.max[i]));
  }
  return d;
}

TEST(Backproject, FixedPointWithinHalfMillimetreOutToTwoMetres) {
  std::mt19937 rng(3);
  double worst_mm = 0;
  for (int w : {1, 17, 64, 320}) {
    for (int h : {1, 9, 240}) {
      if (w * h > 320 * 60) continue;
      BackprojectParams p = random_params(rng, w, h);
      p.workspace = Box3{{-1.5f, -1.5f, -1.5f}, {1.5f, 1.5f, 1.5f}};
      const auto depth = random_depth(rng, w * h, 2000);
      std::vector<std::int32_t> ax(3 * w), ay(3 * h);
      const BackprojectFixedParams f = prepare_backproject_fixed(p, ax.data(), ay.data());
      ASSERT_FALSE(f.rays_clamped);
      Output a(w * h);
      FixedOutput q(w * h);
      backproject_ref(p, depth.data(), a.x.data(), a.y.data(), a.z.data(), a.valid.data());
      BackprojectParams uncropped = p;
      uncropped.workspace = Box3{{-1e9f, -1e9f, -1e9f}, {1e9f, 1e9f, 1e9f}};
      Output all(w * h);
      backproject_ref(uncropped, depth.data(), all.x.data(), all.y.data(), all.z.data(),
                      all.valid.data());
      backproject_fixed(f, depth.data(), q.x.data(), q.y.data(), q.z.data(), q.valid.data());
      for (int i = 0; i < w * h; ++i) {
        if (a.valid[i] != q.valid[i]) {
          // Only a point on the crop boundary (to rounding) may disagree.
          EXPECT_LT(distance_to_box_faces(all.x[i], all.y[i], all.z[i], p.workspace), 1e-5)
              << w << "x" << h << " pixel " << i << " float (" << all.x[i] << ", " << all.y[i]
              << ", " << all.z[i] << ") valid " << int(a.valid[i]) << " fixed ("
              << q10mm_to_metres(q.x[i]) << ", " << q10mm_to_metres(q.y[i]) << ", "
              << q10mm_to_metres(q.z[i]) << ") valid " << int(q.valid[i]);
          continue;
        }
        if (!a.valid[i]) continue;
        const double ex = std::abs(q10mm_to_metres(q.x[i]) - a.x[i]) * 1000;
        const double ey = std::abs(q10mm_to_metres(q.y[i]) - a.y[i]) * 1000;
        const double ez = std::abs(q10mm_to_metres(q.z[i]) - a.z[i]) * 1000;
        worst_mm = std::max({worst_mm, ex, ey, ez});
      }
    }
  }
  EXPECT_LE(worst_mm, 0.5);
  // The float reference itself carries ~1e-4 mm of rounding at 2 m; the fixed path is far
  // inside the requirement. Record it so a regression in the Q formats shows.
  EXPECT_LE(worst_mm, 0.01);
  std::printf("fixed vs float worst error: %.6f mm\n", worst_mm);
}

TEST(Backproject, FixedPointHandlesFullDepthRange) {
  BackprojectParams p;
  p.width = 3;
  p.height = 1;
  p.intrinsics = {1.0f, 1.0f, 0.0f, 0.0f};  // extreme slope: u = 2 -> 2 m per metre of depth
  p.workspace = Box3{{-1e6f, -1e6f, -1e6f}, {1e6f, 1e6f, 1e6f}};
  std::vector<std::uint16_t> depth = {65535, 65535, 65535};
  std::vector<std::int32_t> ax(9), ay(3);
  const auto f = prepare_backproject_fixed(p, ax.data(), ay.data());
  FixedOutput q(3);
  backproject_fixed(f, depth.data(), q.x.data(), q.y.data(), q.z.data(), q.valid.data());
  EXPECT_FALSE(f.rays_clamped);
  EXPECT_EQ(q.valid[2], 1);
  EXPECT_NEAR(q10mm_to_metres(q.x[2]), 131.07, 1e-6);
  EXPECT_NEAR(q10mm_to_metres(q.z[2]), 65.535, 1e-6);
}

TEST(Backproject, FixedPointFlagsFieldOfViewItCannotRepresent) {
  BackprojectParams p;
  p.width = 100;
  p.height = 1;
  p.intrinsics = {5.0f, 5.0f, 0.0f, 0.0f};  // u = 99 -> slope 19.8 > kMaxRaySlope
  std::vector<std::int32_t> ax(300), ay(3);
  EXPECT_TRUE(prepare_backproject_fixed(p, ax.data(), ay.data()).rays_clamped);
  p.intrinsics.fx = p.intrinsics.fy = 0.0f;  // division by zero: inf and NaN slopes
  EXPECT_TRUE(prepare_backproject_fixed(p, ax.data(), ay.data()).rays_clamped);
}

TEST(Backproject, MetresToQ10Saturates) {
  EXPECT_EQ(metres_to_q10mm(0.001), 1024);
  EXPECT_EQ(metres_to_q10mm(-0.001), -1024);
  EXPECT_EQ(metres_to_q10mm(1e9), INT32_MAX);
  EXPECT_EQ(metres_to_q10mm(-1e9), -INT32_MAX);
  EXPECT_EQ(metres_to_q10mm(std::nan("")), 0);
}

TEST(Backproject, NoHeapAllocation) {
  std::mt19937 rng(4);
  const int w = 320, h = 24;
  const BackprojectParams p = random_params(rng, w, h);
  const auto depth = random_depth(rng, w * h, 2000);
  Output o(w * h);
  FixedOutput q(w * h);
  std::vector<std::int32_t> ax(3 * w), ay(3 * h);
  const auto f = prepare_backproject_fixed(p, ax.data(), ay.data());
  test::AllocCounter counter;
  for (int i = 0; i < 50; ++i) {
    backproject(p, depth.data(), o.x.data(), o.y.data(), o.z.data(), o.valid.data());
    backproject_fixed(f, depth.data(), q.x.data(), q.y.data(), q.z.data(), q.valid.data());
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
