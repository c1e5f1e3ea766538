#include "sim_bullet/twin_parts_backbone.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "sim_bullet/camera_rig.h"
#include "sim_bullet/object_catalog.h"
#include "sim_bullet/rasterizer.h"
#include "tests/support/alloc_counter.h"

namespace gendp::sim {
namespace {

double cosine(const float* a, const float* b, int d) {
  double ab = 0, aa = 0, bb = 0;
  for (int k = 0; k < d; ++k)
    ab += double(a[k]) * b[k], aa += double(a[k]) * a[k], bb += double(b[k]) * b[k];
  return ab / std::sqrt(aa * bb);
}

// One instance on the table seen by the 4 rig views: the feature grids and, per cell, the
// part that covers the whole cell (0 if the cell is mixed or background).
constexpr double kDominant = 0.5;

struct Features {
  std::vector<std::vector<float>> grids;
  std::vector<std::vector<std::uint16_t>> pure_part;
};

Features features_of(const ObjectInstance& inst, std::uint16_t instance_label, double yaw,
                     TwinPartsBackbone& backbone) {
  TriangleMesh table = make_box({0.6, 0.6, 0.02}, kPartTable, Material{});
  Scene scene;
  scene.objects.push_back({&table, RigidTransform::translation({0, 0, -0.02}), 1});
  scene.objects.push_back({&inst.mesh,
                           RigidTransform::from_yaw(yaw, {0.0, 0.1, inst.physics.rest_height}),
                           instance_label});
  Rasterizer raster({});
  const BackboneShape s = backbone.shape();
  Features f;
  int view = 0;
  // Close views so the handle spans whole patch cells (at the rig's distance a handle is a
  // few pixels wide and no cell is dominated by it).
  CameraRigConfig close;
  close.target = {0.0, 0.1, 0.05};
  close.radius = 0.25;
  close.bottom_height = 0.1;
  close.top_height = 0.3;
  close.bottom_azimuth_deg = close.top_azimuth_deg = 20;
  for (const CameraModel& cam : make_camera_rig(close)) {
    RenderedView v(240, 320);
    raster.render(scene, cam, Lighting{}, v.outputs());
    std::vector<float> grid(std::size_t(s.grid_h) * s.grid_w * s.dim);
    BackboneInput in{
        {v.rgb.data(), 240, 320}, {v.part.data(), 240, 320}, {v.instance.data(), 240, 320}, view++};
    EXPECT_TRUE(backbone.compute(in, {grid.data(), s.grid_h, s.grid_w, s.dim}).ok());
    // The part covering at least kDominant of the cell's pixels (0 if none): handles and tips
    // are only a few pixels wide at the rig's distance, so few cells are pure.
    std::vector<std::uint16_t> pure(std::size_t(s.grid_h) * s.grid_w, 0);
    for (int gy = 0; gy < s.grid_h; ++gy)
      for (int gx = 0; gx < s.grid_w; ++gx) {
        int count[kPartCount] = {};
        for (int y = gy * 10; y < gy * 10 + 10; ++y)
          for (int x = gx * 10; x < gx * 10 + 10; ++x) {
            const std::size_t i = std::size_t(y) * 320 + x;
            if (v.instance[i] == instance_label) ++count[v.part[i]];
          }
        for (int p = 1; p < kPartCount; ++p)
          if (count[p] >= kDominant * 100)
            pure[std::size_t(gy) * s.grid_w + gx] = static_cast<std::uint16_t>(p);
      }
    f.grids.push_back(std::move(grid));
    f.pure_part.push_back(std::move(pure));
  }
  return f;
}

// Mean cosine between pure cells of part pa in a and pure cells of part pb in b.
double mean_similarity(const Features& a, std::uint16_t pa, const Features& b, std::uint16_t pb,
                       int dim, int* pairs) {
  double sum = 0;
  int n = 0;
  for (std::size_t va = 0; va < a.grids.size(); ++va)
    for (std::size_t ca = 0; ca < a.pure_part[va].size(); ++ca) {
      if (a.pure_part[va][ca] != pa) continue;
      for (std::size_t vb = 0; vb < b.grids.size(); ++vb)
        for (std::size_t cb = 0; cb < b.pure_part[vb].size(); ++cb) {
          if (b.pure_part[vb][cb] != pb) continue;
          sum += cosine(&a.grids[va][ca * dim], &b.grids[vb][cb * dim], dim);
          ++n;
        }
    }
  *pairs = n;
  return n ? sum / n : 0.0;
}

TEST(TwinPartsBackbone, NameSaysSimulatedAndShapeIsTheSpecGrid) {
  TwinPartsBackbone b;
  EXPECT_NE(std::string(b.name()).find("simulated"), std::string::npos);
  EXPECT_EQ(b.shape().grid_h, 24);
  EXPECT_EQ(b.shape().grid_w, 32);
  EXPECT_EQ(b.shape().dim, 384);
  TwinPartsConfig c;
  c.dim = 0;
  EXPECT_THROW(TwinPartsBackbone{c}, InitError);
}

TEST(TwinPartsBackbone, SamePartAcrossInstancesIsMoreSimilarThanOtherParts) {
  ObjectCatalog cat;
  TwinPartsBackbone backbone;
  const int d = backbone.shape().dim;
  const ObjectInstance train = cat.make("mug_train_00"), test = cat.make("mug_test_01");
  // Handle towards the cameras (+x side of the rig) in both.
  const Features a = features_of(train, 11, 0.0, backbone),
                 b = features_of(test, 12, 0.3, backbone);
  int n_same = 0, n_cross = 0, n_body = 0;
  const double handle_handle = mean_similarity(a, kPartMugHandle, b, kPartMugHandle, d, &n_same);
  const double body_body = mean_similarity(a, kPartMugBody, b, kPartMugBody, d, &n_body);
  const double handle_body = mean_similarity(a, kPartMugHandle, b, kPartMugBody, d, &n_cross);
  ASSERT_GT(n_same, 0);
  ASSERT_GT(n_cross, 0);
  ASSERT_GT(n_body, 0);
  RecordProperty("mug_handle_handle_cos", std::to_string(handle_handle));
  RecordProperty("mug_body_body_cos", std::to_string(body_body));
  RecordProperty("mug_handle_body_cos", std::to_string(handle_body));
  // DINOv2-like: same part across instances ~0.6-0.8, different parts ~0-0.3.
  EXPECT_GT(handle_handle, 0.6);
  EXPECT_LT(handle_handle, 0.85);
  EXPECT_GT(body_body, 0.6);
  EXPECT_GT(handle_body, 0.0);
  EXPECT_LT(handle_body, 0.3);
  EXPECT_GT(handle_handle - handle_body, 0.3);

  const ObjectInstance p0 = cat.make("pencil_train_00"), p1 = cat.make("pencil_test_00");
  // Pencils lie across the view; seen from the rig their tips are small: use a 1-cell tip.
  const Features pa = features_of(p0, 21, 1.2, backbone), pb = features_of(p1, 22, 1.2, backbone);
  int nt = 0, nb = 0;
  const double body_body_p = mean_similarity(pa, kPartPencilBody, pb, kPartPencilBody, d, &nb);
  ASSERT_GT(nb, 0);
  EXPECT_GT(body_body_p, 0.6);
  // Tips are rarely a pure cell; compare noise-free pixel descriptors instead.
  std::vector<float> t0(d), t1(d), b1(d);
  ASSERT_TRUE(backbone.pixel_descriptor(kPartPencilTip, 21, t0.data()).ok());
  ASSERT_TRUE(backbone.pixel_descriptor(kPartPencilTip, 22, t1.data()).ok());
  ASSERT_TRUE(backbone.pixel_descriptor(kPartPencilBody, 22, b1.data()).ok());
  EXPECT_GT(cosine(t0.data(), t1.data(), d), 0.7);
  EXPECT_LT(cosine(t0.data(), b1.data(), d), 0.3);
  (void)nt;
  // Other categories are nearly orthogonal.
  std::vector<float> m(d);
  ASSERT_TRUE(backbone.pixel_descriptor(kPartMugHandle, 21, m.data()).ok());
  EXPECT_LT(std::fabs(cosine(m.data(), t1.data(), d)), 0.2);
}

TEST(TwinPartsBackbone, TrainReferencesPickTheHandleOnAnUnseenMug) {
  // References from 4 train instance labels; the best-matching cells of an unseen mug's
  // rendered features for the handle reference are handle cells.
  ObjectCatalog cat;
  TwinPartsBackbone backbone;
  const int d = backbone.shape().dim;
  const std::uint16_t train[] = {101, 102, 103, 104};
  std::vector<float> handle_ref(d), body_ref(d);
  ASSERT_TRUE(backbone.part_reference(kPartMugHandle, train, 4, handle_ref.data()).ok());
  ASSERT_TRUE(backbone.part_reference(kPartMugBody, train, 4, body_ref.data()).ok());
  EXPECT_LT(cosine(handle_ref.data(), body_ref.data(), d), 0.35);
  const Features f = features_of(cat.make("mug_test_02"), 200, 0.2, backbone);
  int handle_cells = 0, handle_top = 0;
  for (std::size_t v = 0; v < f.grids.size(); ++v) {
    // The 3 cells most similar to the handle reference in this view.
    std::vector<std::pair<double, std::size_t>> sims;
    for (std::size_t c = 0; c < f.pure_part[v].size(); ++c)
      sims.push_back({cosine(&f.grids[v][c * d], handle_ref.data(), d), c});
    std::sort(sims.rbegin(), sims.rend());
    for (int k = 0; k < 3; ++k) {
      ++handle_cells;
      if (f.pure_part[v][sims[k].second] == kPartMugHandle) ++handle_top;
    }
  }
  EXPECT_GE(handle_top, handle_cells * 2 / 3) << handle_top << " of " << handle_cells;
  std::uint16_t none = 0;
  EXPECT_EQ(backbone.part_reference(kPartMugHandle, &none, 0, handle_ref.data()).code,
            StepCode::kBadInput);
}

TEST(TwinPartsBackbone, DeterministicForAnImageAndZeroAllocationsPerCompute) {
  ObjectCatalog cat;
  const ObjectInstance mug = cat.make("mug_train_02");
  Scene scene;
  scene.objects.push_back({&mug.mesh, RigidTransform::translation({0, 0.1, 0}), 5});
  Rasterizer raster({});
  RenderedView v(240, 320);
  const auto cams = make_camera_rig();
  raster.render(scene, cams[0], Lighting{}, v.outputs());  // warm-up sizes the scratch
  TwinPartsBackbone backbone;
  const BackboneShape s = backbone.shape();
  std::vector<float> g1(std::size_t(s.grid_h) * s.grid_w * s.dim), g2(g1.size());
  const BackboneInput in{
      {v.rgb.data(), 240, 320}, {v.part.data(), 240, 320}, {v.instance.data(), 240, 320}, 0};
  const FeatureGridSpan o1{g1.data(), s.grid_h, s.grid_w, s.dim},
      o2{g2.data(), s.grid_h, s.grid_w, s.dim};
  {
    test::AllocCounter counter;
    for (int i = 0; i < 20; ++i) {
      ASSERT_TRUE(backbone.compute(in, i % 2 ? o2 : o1).ok());
      raster.render(scene, cams[i % 4], Lighting{}, v.outputs(), i);
      raster.render(scene, cams[0], Lighting{}, v.outputs(), i);
    }
    EXPECT_EQ(counter.allocations(), 0u);
  }
  ASSERT_TRUE(backbone.compute(in, o1).ok());
  ASSERT_TRUE(backbone.compute(in, o2).ok());
  EXPECT_EQ(g1, g2);
  // Another view index draws other noise.
  BackboneInput other = in;
  other.view_index = 1;
  ASSERT_TRUE(backbone.compute(other, o2).ok());
  EXPECT_NE(g1, g2);
}

TEST(TwinPartsBackbone, BadInputIsAStatusNotAThrow) {
  TwinPartsBackbone backbone;
  const BackboneShape s = backbone.shape();
  std::vector<std::uint16_t> labels(240 * 320, 0);
  std::vector<float> g(std::size_t(s.grid_h) * s.grid_w * s.dim);
  const FeatureGridSpan out{g.data(), s.grid_h, s.grid_w, s.dim};
  BackboneInput in{{nullptr, 0, 0}, {labels.data(), 240, 320}, {labels.data(), 240, 320}, 0};
  EXPECT_TRUE(backbone.compute(in, out).ok());  // colour is optional
  BackboneInput missing = in;
  missing.part_labels.labels = nullptr;
  EXPECT_EQ(backbone.compute(missing, out).code, StepCode::kMissingView);
  BackboneInput small = in;
  small.part_labels.height = 120;
  EXPECT_EQ(backbone.compute(small, out).code, StepCode::kBadInput);
  EXPECT_EQ(backbone.compute(in, {g.data(), 12, 16, s.dim}).code, StepCode::kBadInput);
  labels[500] = 999;  // not a part id
  EXPECT_EQ(backbone.compute(in, out).code, StepCode::kBadInput);
}

}  // namespace
}  // namespace gendp::sim
