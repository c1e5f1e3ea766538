#include "kernels/voxel_grid.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "tests/support/alloc_counter.h"

namespace gendp::kernels {
namespace {

using test::Cloud;

VoxelGridParams hang_mug_grid() {
  VoxelGridParams p;
  p.voxel_size = 0.002f;
  p.bounds = Box3{{-0.35f, -0.3f, 0.01f}, {0.35f, 0.5f, 0.5f}};
  return p;
}

TEST(VoxelGrid, HandComputedCentroidsInKeyOrder) {
  VoxelGridParams p;
  p.voxel_size = 1.0f;
  p.bounds = Box3{{0, 0, 0}, {2, 2, 2}};
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Cloud in(7);
  const float pts[7][3] = {{0.0f, 1.2f, 0.0f},   // cell (0,1,0), key 3
                           {0.1f, 0.1f, 0.1f},   // cell 0
                           {1.5f, 0.0f, 0.0f},   // cell 1
                           {-0.1f, 0.0f, 0.0f},  // outside: dropped
                           {0.3f, 0.5f, 0.2f},   // cell 0
                           {nan, 0.0f, 0.0f},    // not finite: dropped
                           {2.5f, 2.5f, 2.5f}};  // cell (2,2,2), key 26
  for (int i = 0; i < 7; ++i) {
    in.x[i] = pts[i][0];
    in.y[i] = pts[i][1];
    in.z[i] = pts[i][2];
  }
  for (bool fast : {false, true}) {
    Cloud out(7);
    std::vector<std::uint32_t> scratch(voxel_downsample_scratch_u32(7));
    const auto n = fast ? voxel_downsample(p, in.view(), out.span(), scratch.data())
                        : voxel_downsample_ref(p, in.view(), out.span(), scratch.data());
    ASSERT_EQ(n, 4);
    EXPECT_FLOAT_EQ(out.x[0], 0.2f);
    EXPECT_FLOAT_EQ(out.y[0], 0.3f);
    EXPECT_FLOAT_EQ(out.z[0], 0.15f);
    EXPECT_FLOAT_EQ(out.x[1], 1.5f);
    EXPECT_FLOAT_EQ(out.y[2], 1.2f);
    EXPECT_FLOAT_EQ(out.z[3], 2.5f);
  }
}

TEST(VoxelGrid, RadixPathIsBitIdenticalToReference) {
  std::mt19937 rng(21);
  const VoxelGridParams p = hang_mug_grid();
  std::uniform_real_distribution<float> ux(-0.4f, 0.4f), uy(-0.35f, 0.55f), uz(0.0f, 0.55f);
  for (int n : {0, 1, 7, 100, 5000, 60000}) {
    Cloud in(n);
    for (int i = 0; i < n; ++i) {
      // Cluster half the points so voxels hold several.
      const bool cluster = i % 2 == 0;
      in.x[i] = cluster ? 0.01f * ux(rng) : ux(rng);
      in.y[i] = cluster ? 0.01f * uy(rng) : uy(rng);
      in.z[i] = cluster ? 0.2f + 0.01f * uz(rng) : uz(rng);
    }
    Cloud a(n), b(n);
    std::vector<std::uint32_t> scratch(voxel_downsample_scratch_u32(n));
    const auto na = voxel_downsample_ref(p, in.view(), a.span(), scratch.data());
    const auto nb = voxel_downsample(p, in.view(), b.span(), scratch.data());
    ASSERT_EQ(na, nb) << n;
    a.x.resize(na), a.y.resize(na), a.z.resize(na), b.x.resize(nb), b.y.resize(nb), b.z.resize(nb);
    // Bitwise: compare the float arrays as integers.
    auto bits = [](const std::vector<float>& v) {
      std::vector<std::uint32_t> out(v.size());
      if (!v.empty()) std::memcpy(out.data(), v.data(), v.size() * sizeof(float));
      return out;
    };
    EXPECT_EQ(bits(a.x), bits(b.x));
    EXPECT_EQ(bits(a.y), bits(b.y));
    EXPECT_EQ(bits(a.z), bits(b.z));
    // One output per distinct occupied cell, each inside its cell's box.
    std::set<std::int64_t> cells;
    for (int i = 0; i < n; ++i) {
      const double gx = std::floor((in.x[i] - p.bounds.min[0]) / p.voxel_size);
      const double gy = std::floor((in.y[i] - p.bounds.min[1]) / p.voxel_size);
      const double gz = std::floor((in.z[i] - p.bounds.min[2]) / p.voxel_size);
      const auto d = voxel_grid_dims(p);
      if (gx < 0 || gy < 0 || gz < 0 || gx >= d.nx || gy >= d.ny || gz >= d.nz) continue;
      cells.insert(static_cast<std::int64_t>(gx + d.nx * (gy + d.ny * gz)));
    }
    EXPECT_EQ(static_cast<std::size_t>(na), cells.size());
  }
}

TEST(VoxelGrid, InvalidGridsGiveNoPoints) {
  Cloud in(3), out(3);
  std::vector<std::uint32_t> scratch(voxel_downsample_scratch_u32(3));
  VoxelGridParams p = hang_mug_grid();
  p.voxel_size = 0.0f;
  EXPECT_FALSE(voxel_grid_dims(p).valid);
  EXPECT_EQ(voxel_downsample(p, in.view(), out.span(), scratch.data()), 0);
  p.voxel_size = -1.0f;
  EXPECT_EQ(voxel_downsample_ref(p, in.view(), out.span(), scratch.data()), 0);
  p.voxel_size = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(voxel_grid_dims(p).valid);
  p = hang_mug_grid();
  p.bounds.max[0] = -1.0f;  // max < min
  EXPECT_FALSE(voxel_grid_dims(p).valid);
  p = hang_mug_grid();
  p.voxel_size = 1e-5f;  // 70000 × 80000 × 49000 cells: more than 2^32
  EXPECT_FALSE(voxel_grid_dims(p).valid);
  EXPECT_EQ(voxel_downsample(p, in.view(), out.span(), scratch.data()), 0);
  const auto d = voxel_grid_dims(hang_mug_grid());
  EXPECT_TRUE(d.valid);
  // 0.7 m / 2 mm: 350 or 351 cells depending on float rounding of the bounds.
  EXPECT_GE(d.nx, 350);
  EXPECT_LE(d.nx, 351);
  EXPECT_GE(d.ny, 400);
  EXPECT_LE(d.ny, 401);
  // A point exactly on bounds.max lands in the last cell, not outside.
  Cloud corner(1), one(1);
  corner.x[0] = 0.35f;
  corner.y[0] = 0.5f;
  corner.z[0] = 0.5f;
  EXPECT_EQ(voxel_downsample(hang_mug_grid(), corner.view(), one.span(), scratch.data()), 1);
}

TEST(VoxelGrid, NoHeapAllocation) {
  std::mt19937 rng(22);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  const int n = 20000;
  Cloud in(n), out(n);
  for (int i = 0; i < n; ++i) {
    in.x[i] = u(rng);
    in.y[i] = u(rng);
    in.z[i] = 0.25f + u(rng) * 0.5f;
  }
  std::vector<std::uint32_t> scratch(voxel_downsample_scratch_u32(n));
  const VoxelGridParams p = hang_mug_grid();
  test::AllocCounter counter;
  std::int64_t total = 0;
  for (int i = 0; i < 20; ++i) total += voxel_downsample(p, in.view(), out.span(), scratch.data());
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_GT(total, 0);
}

}  // namespace
}  // namespace gendp::kernels
