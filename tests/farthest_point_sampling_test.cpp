#include "kernels/farthest_point_sampling.h"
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

// Points on the surfaces of a few boxes, like a cropped tabletop scene.
Cloud surface_cloud(std::mt19937& rng, int n) {
  Cloud c(n);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < n; ++i) {
    const int obj = static_cast<int>(rng() % 4);
    const float ox = 0.2f * obj - 0.3f, size = 0.05f + 0.03f * obj;
    const int face = static_cast<int>(rng() % 3);
    float p[3] = {u(rng) * size, u(rng) * size, u(rng) * size};
    p[face] = (rng() % 2) * size;
    c.x[i] = ox + p[0];
    c.y[i] = p[1] - 0.1f;
    c.z[i] = p[2] + 0.01f;
  }
  return c;
}

std::vector<std::int32_t> run_ref(const Cloud& c, std::int64_t k) {
  std::vector<std::int32_t> out(std::max<std::int64_t>(k, 1), -7);
  std::vector<float> dist(c.x.size() + 1);
  const auto m = fps_ref(c.view(), k, out.data(), dist.data());
  out.resize(m);
  return out;
}

std::vector<std::int32_t> run_fast(const Cloud& c, std::int64_t k) {
  std::vector<std::int32_t> out(std::max<std::int64_t>(k, 1), -7);
  test::AlignedScratch scratch(fps_scratch_bytes(static_cast<std::int64_t>(c.x.size())));
  void* aligned = scratch.get();
  const auto m = fps(c.view(), k, out.data(), aligned);
  out.resize(m);
  return out;
}

TEST(FarthestPointSampling, HandComputedLine) {
  // Points on a line at 0, 1, 2, 10: start at 0, then 10 (farthest); squared distances to
  // {0, 10} are then 1 (x = 1) and 4 (x = 2), so 2 comes next, then 1.
  Cloud c(4);
  c.x = {0.0f, 1.0f, 2.0f, 10.0f};
  const std::vector<std::int32_t> expected = {0, 3, 2, 1};
  EXPECT_EQ(run_ref(c, 4), expected);
  EXPECT_EQ(run_fast(c, 4), expected);
}

TEST(FarthestPointSampling, BucketedPathMatchesReferenceExactly) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (int n : {1, 2, 7, 17, 100, 1000, 5000, 20000}) {
    for (bool surface : {false, true}) {
      Cloud c = surface ? surface_cloud(rng, n) : Cloud(n);
      if (!surface) {
        for (int i = 0; i < n; ++i) {
          c.x[i] = u(rng);
          c.y[i] = u(rng);
          c.z[i] = u(rng);
        }
      }
      for (std::int64_t k : {std::int64_t{1}, std::int64_t{5}, std::int64_t{std::min(n, 512)}}) {
        ASSERT_EQ(run_ref(c, k), run_fast(c, k))
            << "n=" << n << " k=" << k << " surface=" << surface;
      }
    }
  }
}

TEST(FarthestPointSampling, DuplicatesAndKLargerThanN) {
  Cloud c(6);
  c.x = {1, 1, 2, 2, 1, 3};  // duplicates: ties go to the lowest index
  const auto ref = run_ref(c, 10);
  EXPECT_EQ(ref, run_fast(c, 10));
  ASSERT_EQ(ref.size(), 10u);
  EXPECT_EQ(ref[0], 0);
  EXPECT_EQ(ref[1], 5);  // x = 3
  EXPECT_EQ(ref[2], 2);  // x = 2, lowest index of the two
  // Then everything has distance 0: index 0 repeats.
  for (std::size_t i = 3; i < ref.size(); ++i) EXPECT_EQ(ref[i], 0) << i;
}

TEST(FarthestPointSampling, NonFinitePointsAreNeverPicked) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::mt19937 rng(32);
  Cloud c = surface_cloud(rng, 300);
  c.x[7] = nan;
  c.y[50] = inf;
  c.z[120] = -inf;
  auto ref = run_ref(c, 100);
  EXPECT_EQ(ref, run_fast(c, 100));
  for (auto i : ref) EXPECT_TRUE(i != 7 && i != 50 && i != 120);
  c.x[0] = nan;  // index 0 is still first; the next pick is the first finite point
  ref = run_ref(c, 50);
  EXPECT_EQ(ref, run_fast(c, 50));
  EXPECT_EQ(ref[0], 0);
  EXPECT_EQ(ref[1], 1);
  Cloud all_nan(5);
  for (auto& v : all_nan.x) v = nan;
  EXPECT_EQ(run_ref(all_nan, 3), (std::vector<std::int32_t>{0, 0, 0}));
  EXPECT_EQ(run_fast(all_nan, 3), (std::vector<std::int32_t>{0, 0, 0}));
}

TEST(FarthestPointSampling, EmptyInputsWriteNothing) {
  Cloud empty(0);
  EXPECT_TRUE(run_ref(empty, 10).empty());
  EXPECT_TRUE(run_fast(empty, 10).empty());
  Cloud c(3);
  EXPECT_TRUE(run_ref(c, 0).empty());
  EXPECT_TRUE(run_fast(c, 0).empty());
  EXPECT_TRUE(run_fast(c, -1).empty());
}

TEST(FarthestPointSampling, NoHeapAllocation) {
  std::mt19937 rng(33);
  const Cloud c = surface_cloud(rng, 20000);
  std::vector<std::int32_t> out(1000);
  test::AlignedScratch scratch(fps_scratch_bytes(20000));
  void* aligned = scratch.get();
  test::AllocCounter counter;
  for (int i = 0; i < 5; ++i) fps(c.view(), 1000, out.data(), aligned);
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace gendp::kernels
