// Parity and edge-case tests of the semantic-field kernels: field fusion, radius exclusion,
// clamped cosine similarity.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "kernels/cosine_similarity.h"
#include "kernels/field_fusion.h"
#include "kernels/radius_exclusion.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/test_data.h"
#include "tests/support/test_geometry.h"

namespace gendp::kernels {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Random views looking roughly at the origin, random depth near the points' depth.
struct RandomViews {
  RandomViews(int nv, int w, int h, int gh, int gw, int dim, unsigned seed) {
    std::mt19937 rng(seed);
    depth.resize(nv);
    grids.resize(nv);
    views.resize(nv);
    for (int v = 0; v < nv; ++v) {
      Pose cam_to_world = test::random_pose(rng, 0.1f);
      // Put the camera 1 m behind the origin along its own z axis.
      for (int a = 0; a < 3; ++a) cam_to_world.t[a] = -cam_to_world.r[a * 3 + 2];
      views[v].projection =
          ViewProjection{w, h, test::random_intrinsics(rng, w, h), test::inverse(cam_to_world)};
      depth[v].resize(static_cast<std::size_t>(w) * h);
      for (auto& d : depth[v])
        d = (rng() % 9 == 0) ? 0 : static_cast<std::uint16_t>(950 + rng() % 100);
      grids[v] = test::random_vector(static_cast<std::size_t>(gh) * gw * dim, rng);
      views[v].depth = depth[v].data();
      views[v].features = FeatureGridView{grids[v].data(), gh, gw, dim};
    }
  }
  std::vector<std::vector<std::uint16_t>> depth;
  std::vector<std::vector<float>> grids;
  std::vector<FieldViewInput> views;
};

test::Cloud random_points(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  test::Cloud c(n);
  for (int i = 0; i < n; ++i) {
    c.x[i] = u(rng);
    c.y[i] = u(rng);
    c.z[i] = u(rng);
  }
  if (n > 3) {
    c.x[1] = kNaN;
    c.z[2] = kInf;
    c.x[3] = 50.0f;  // far outside every image
  }
  return c;
}

struct FusionResult {
  FusionResult(int n, int dim) : dist(n), count(n), feat(static_cast<std::size_t>(n) * dim) {}
  FieldFusionOutput out(bool features) {
    return {dist.data(), count.data(), features ? feat.data() : nullptr};
  }
  std::vector<float> dist;
  std::vector<std::int32_t> count;
  std::vector<float> feat;
};

TEST(FieldFusion, OptimisedMatchesReferenceBitForBit) {
  for (int dim : {1, 7, 16, 33, 384}) {
    for (int nv : {1, 4, 10}) {
      RandomViews rv(nv, 64, 48, 6, 8, dim, 100 + dim + nv);
      if (nv == 4) rv.views[2].depth = nullptr;  // a missing view
      const int n = 300;
      test::Cloud pts = random_points(n, 7 + dim);
      std::vector<float> scratch(field_fusion_scratch_floats(nv, dim));
      FusionResult ref(n, dim), opt(n, dim);
      field_fusion_ref(rv.views.data(), nv, dim, 0.02f, pts.view(), ref.out(true), scratch.data());
      test::AllocCounter allocs;
      field_fusion(rv.views.data(), nv, dim, 0.02f, pts.view(), opt.out(true), scratch.data());
      EXPECT_EQ(allocs.allocations(), 0u);
      EXPECT_TRUE(same_bits(ref.dist, opt.dist)) << "dim " << dim << " views " << nv;
      EXPECT_TRUE(same_bits(ref.count, opt.count));
      EXPECT_TRUE(same_bits(ref.feat, opt.feat)) << "dim " << dim << " views " << nv;
      // Distance-only mode gives the same distances.
      FusionResult donly(n, dim);
      field_fusion(rv.views.data(), nv, dim, 0.02f, pts.view(), donly.out(false), scratch.data());
      EXPECT_TRUE(same_bits(ref.dist, donly.dist));
      // Non-finite and far points: no valid view, distance 1e3, zero feature.
      for (int i : {1, 2, 3}) {
        EXPECT_EQ(ref.count[i], 0);
        EXPECT_EQ(ref.dist[i], 1e3f);
        for (int c = 0; c < dim; ++c) EXPECT_EQ(ref.feat[i * dim + c], 0.0f);
      }
      int some_valid = 0;
      for (int i = 0; i < n; ++i) some_valid += ref.count[i] > 0;
      EXPECT_GT(some_valid, n / 4);
    }
  }
}

// One view, identity camera, one point: every quantity by hand.
TEST(FieldFusion, HandComputedSinglePoint) {
  const int w = 5, h = 5, dim = 2;
  std::vector<std::uint16_t> depth(w * h, 0);
  FieldViewInput view;
  view.projection = ViewProjection{w, h, Intrinsics{2.0f, 2.0f, 2.0f, 2.0f}, Pose{}, 0.001f};
  view.depth = depth.data();
  // 2x2 grid, align corners: image (0..4) -> grid (0..1); the point projects to u = v = 2
  // -> grid (0.5, 0.5): the mean of the four cells.
  std::vector<float> grid = {1, 10, 3, 30, 5, 50, 7, 70};
  view.features = FeatureGridView{grid.data(), 2, 2, dim};
  float px = 0, py = 0, pz = 0.5f;
  const PointsView p{&px, &py, &pz, 1};
  std::vector<float> scratch(field_fusion_scratch_floats(1, dim));
  for (const auto& [mm, want_valid] : std::vector<std::pair<int, bool>>{
           {500, true}, {530, true}, {470, false}, {490, true}, {479, false}, {0, false}}) {
    depth[2 * w + 2] = static_cast<std::uint16_t>(mm);
    float dist, feat[2];
    std::int32_t count;
    field_fusion_ref(&view, 1, dim, 0.02f, p, {&dist, &count, feat}, scratch.data());
    float dist2, feat2[2];
    std::int32_t count2;
    field_fusion(&view, 1, dim, 0.02f, p, {&dist2, &count2, feat2}, scratch.data());
    EXPECT_EQ(dist, dist2);
    EXPECT_EQ(feat[0], feat2[0]);
    EXPECT_EQ(feat[1], feat2[1]);
    ASSERT_EQ(count, want_valid ? 1 : 0) << mm;
    if (!want_valid) {
      EXPECT_EQ(dist, 1e3f);
      EXPECT_EQ(feat[0], 0.0f);
      continue;
    }
    const double d = mm / 1000.0 - 0.5;
    const double clamped = std::min(std::max(d, -0.02), 0.02);
    const double weight = std::exp(std::min(0.02 - std::fabs(d), 0.0) / 0.02);
    EXPECT_NEAR(dist, clamped / (1 + 1e-6), 1e-6) << mm;
    EXPECT_NEAR(feat[0], weight * 4.0 / (1 + 1e-6), 1e-5) << mm;
    EXPECT_NEAR(feat[1], weight * 40.0 / (1 + 1e-6), 1e-4) << mm;
  }
}

TEST(RadiusExclusion, OptimisedMatchesReference) {
  std::mt19937 rng(3);
  for (int m : {0, 1, 5, 200, 3000}) {
    for (float r : {0.0f, 0.003f, 0.01f, 0.05f, -1.0f, kNaN}) {
      const int n = 2000;
      test::Cloud cand(n), cloud(m);
      std::uniform_real_distribution<float> u(-0.2f, 0.2f);
      for (int i = 0; i < n; ++i) {
        cand.x[i] = u(rng);
        cand.y[i] = u(rng);
        cand.z[i] = u(rng) * 0.2f;
      }
      for (int j = 0; j < m; ++j) {
        cloud.x[j] = u(rng) * 0.5f;
        cloud.y[j] = u(rng) * 0.5f;
        cloud.z[j] = u(rng) * 0.1f;
      }
      if (m > 2) cloud.y[1] = kNaN;
      cand.x[0] = kNaN;
      if (m > 0) {  // exactly on the sphere: kept (strict <)
        cand.x[1] = cloud.x[0] + 0.25f;
        cand.y[1] = cloud.y[0];
        cand.z[1] = cloud.z[0];
      }
      std::vector<std::uint8_t> ka(n), kb(n);
      test::AlignedScratch scratch(radius_exclusion_scratch_bytes(m));
      const std::int64_t na = radius_exclusion_ref(cand.view(), cloud.view(), r, ka.data());
      test::AllocCounter allocs;
      const std::int64_t nb =
          radius_exclusion(cand.view(), cloud.view(), r, kb.data(), scratch.get());
      EXPECT_EQ(allocs.allocations(), 0u);
      EXPECT_EQ(na, nb);
      EXPECT_TRUE(same_bits(ka, kb)) << "m " << m << " r " << r;
      EXPECT_EQ(ka[0], 1);
      if (!(r > 0.0f) || m == 0) {
        EXPECT_EQ(na, n);
      }
      if (m >= 200 && r == 0.05f) {
        EXPECT_LT(na, n);  // some really are excluded
      }
    }
  }
}

TEST(RadiusExclusion, HandCases) {
  float cx[] = {0.0f, 0.0095f, 0.0105f, 0.5f}, cy[] = {0, 0, 0, 0}, cz[] = {0, 0, 0, 0};
  float qx[] = {0.0f, kNaN}, qy[] = {0.0f, 0.0f}, qz[] = {0.0f, 0.0f};
  const PointsView cand{cx, cy, cz, 4}, cloud{qx, qy, qz, 2};
  std::uint8_t keep[4];
  test::AlignedScratch scratch(radius_exclusion_scratch_bytes(2));
  EXPECT_EQ(radius_exclusion(cand, cloud, 0.01f, keep, scratch.get()), 2);
  EXPECT_EQ(keep[0], 0);
  EXPECT_EQ(keep[1], 0);
  EXPECT_EQ(keep[2], 1);
  EXPECT_EQ(keep[3], 1);
}

TEST(CosineSimilarity, MatchesReferenceAndHandValues) {
  std::mt19937 rng(9);
  for (int dim : {0, 1, 5, 16, 384, 1024, 4096}) {
    const int n = 37, s = 3;
    std::vector<float> f = test::random_vector(static_cast<std::size_t>(n) * dim, rng);
    std::vector<float> r = test::random_vector(static_cast<std::size_t>(s) * dim, rng);
    if (dim > 0) {
      for (int k = 0; k < dim; ++k) {
        f[0 * dim + k] = 2.5f * r[k];  // parallel to r_0: 1
        f[1 * dim + k] = -r[k];        // antiparallel: clamped to 0
        f[2 * dim + k] = 0.0f;         // a point no view sees: 0
      }
      f[3 * dim] = kNaN;  // NaN -> 0
    }
    const std::int64_t stride = n + 5;
    std::vector<float> a(s * stride, -7.0f), b(s * stride, -7.0f);
    cosine_similarity_clamped_ref(f.data(), n, dim, r.data(), s, a.data(), stride);
    test::AllocCounter allocs;
    cosine_similarity_clamped(f.data(), n, dim, r.data(), s, b.data(), stride);
    EXPECT_EQ(allocs.allocations(), 0u);
    for (int c = 0; c < s; ++c) {
      for (int i = 0; i < n; ++i) {
        const float x = a[c * stride + i];
        EXPECT_NEAR(x, b[c * stride + i], 1e-5f) << dim;
        EXPECT_GE(x, 0.0f);
        EXPECT_LE(x, 1.0f);
        // Independent double check.
        if (dim > 0 && i != 3) {
          double ff = 0, rr = 0, fr = 0;
          for (int k = 0; k < dim; ++k) {
            ff += double(f[i * dim + k]) * f[i * dim + k];
            rr += double(r[c * dim + k]) * r[c * dim + k];
            fr += double(f[i * dim + k]) * r[c * dim + k];
          }
          const double cs = fr / (std::max(std::sqrt(ff), 1e-8) * std::max(std::sqrt(rr), 1e-8));
          EXPECT_NEAR(x, std::clamp(cs, 0.0, 1.0), 1e-6);
        }
      }
      EXPECT_EQ(a[c * stride + n], -7.0f);  // stride padding untouched
    }
    if (dim > 0) {
      EXPECT_NEAR(a[0], 1.0f, 1e-6f);
      EXPECT_EQ(a[1], 0.0f);
      EXPECT_EQ(a[2], 0.0f);
      EXPECT_EQ(b[2], 0.0f);
      EXPECT_EQ(a[3], 0.0f);
      EXPECT_EQ(b[3], 0.0f);
    } else {
      EXPECT_EQ(a[0], 0.0f);
      EXPECT_EQ(b[0], 0.0f);
    }
  }
}

}  // namespace
}  // namespace gendp::kernels
