// The semantic field builder on synthetic scenes with known answers (plane + box seen by
// four cameras, features painted by surface), its documented input handling, determinism,
// zero allocations, and an independent double-precision reference of the whole pipeline.
#include "core/semantic_field.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/field_frame.h"
#include "tests/support/field_scene.h"

namespace gendp {
namespace {

using test::FieldScene;
using test::SceneFrame;

constexpr int kDim = 4, kGh = 24, kGw = 32;

template <class T>
bool same_bits(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// One-hot reference descriptors for plane, box top and box side.
std::vector<float> one_hot_refs() {
  std::vector<float> r(3 * kDim, 0.0f);
  for (int s = 0; s < 3; ++s) r[s * kDim + s] = 1.0f;
  return r;
}

// Camera-frame position and pixel of world point p in view v, in double.
struct Proj {
  double u, v, z;
};
Proj project(const FieldScene& s, int v, const double p[3]) {
  const Matrix4Rows t = s.world_in_camera(v);
  double c[3];
  for (int i = 0; i < 3; ++i)
    c[i] = t[i * 4] * p[0] + t[i * 4 + 1] * p[1] + t[i * 4 + 2] * p[2] + t[i * 4 + 3];
  return {s.fx * c[0] / c[2] + s.cx, s.fy * c[1] / c[2] + s.cy, c[2]};
}

// True surface of a point, or -1 when it is not clearly on one face.
int true_label(const FieldScene& s, const double p[3]) {
  const auto& b = s.box;
  const double e = 1e-3;
  const bool in_x = p[0] > b.min[0] + e && p[0] < b.max[0] - e;
  const bool in_y = p[1] > b.min[1] + e && p[1] < b.max[1] - e;
  const bool in_z = p[2] > b.min[2] + e && p[2] < b.max[2] - e;
  const bool out_xy =
      p[0] < b.min[0] - e || p[0] > b.max[0] + e || p[1] < b.min[1] - e || p[1] > b.max[1] + e;
  if (std::fabs(p[2] - s.table_z) < e && out_xy) return test::kPlane;
  if (std::fabs(p[2] - b.max[2]) < e && in_x && in_y) return test::kBoxTop;
  const bool on_x = std::fabs(p[0] - b.min[0]) < e || std::fabs(p[0] - b.max[0]) < e;
  const bool on_y = std::fabs(p[1] - b.min[1]) < e || std::fabs(p[1] - b.max[1]) < e;
  if (in_z && ((on_x && in_y) || (on_y && in_x))) return test::kBoxSide;
  return -1;
}

// Visibility of p in view v from the scene geometry: 1 visible, 0 not seen (occluded or
// outside the image), -1 too close to an edge to call.
int visibility(const FieldScene& s, int v, const double p[3], int label, int gh, int gw) {
  const Proj q = project(s, v, p);
  if (q.z <= 0) return 0;
  const double W = s.width, H = s.height;
  if (q.u < -1.5 || q.v < -1.5 || q.u > W + 0.5 || q.v > H + 0.5) return 0;
  if (q.u < 1 || q.v < 1 || q.u > W - 2 || q.v > H - 2) return -1;
  // The builder reads depth at the nearest pixel: classify with the ray through it (within
  // 15 mm: weight exactly 1, since that is < mu), and require the neighbouring pixels to
  // agree on the surface (so rounding to another nearest pixel changes nothing).
  const double nu = std::floor(q.u + 0.5), nv = std::floor(q.v + 0.5);
  double t;
  const int centre_label = s.label_at(v, nu, nv, &t);
  int verdict = -1;
  if (centre_label == label && std::fabs(t - q.z) < 0.015) verdict = 1;
  if (t > 0 && t < q.z - 0.05) verdict = 0;
  if (verdict < 0) return -1;
  for (int du = -1; du <= 1; ++du) {
    for (int dv = -1; dv <= 1; ++dv) {
      double tn;
      const int ln = s.label_at(v, nu + du, nv + dv, &tn);
      const bool same =
          verdict == 1 ? (ln == label && std::fabs(tn - q.z) < 0.03) : (tn > 0 && tn < q.z - 0.05);
      if (!same) return -1;
    }
  }
  if (verdict == 1) {  // the four grid corners must show the point's own surface
    const double gx = q.u * (gw - 1) / (W - 1), gy = q.v * (gh - 1) / (H - 1);
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 2; ++i) {
        const double cx = std::floor(gx) + i, cy = std::floor(gy) + j;
        double t;
        if (s.label_at(v, cx * (W - 1) / (gw - 1), cy * (H - 1) / (gh - 1), &t) != label) return -1;
      }
    }
  }
  return verdict;
}

class SemanticFieldScene : public ::testing::Test {
 protected:
  SemanticFieldScene() : frame(scene, kGh, kGw, kDim, test::one_hot_labels(kDim)) {
    frame.gripper = test::Cloud(kG);
    for (int i = 0; i < kG; ++i) {  // a ring of points 5 cm above the table
      frame.gripper.x[i] = -0.25f + 0.01f * i;
      frame.gripper.y[i] = -0.2f;
      frame.gripper.z[i] = 0.08f;
    }
    frame.gripper.x[0] = 20.0f;  // seen by no view
    frame.gripper.y[0] = 20.0f;
    frame.gripper.z[0] = 20.0f;
  }
  SemanticFieldConfig config(int s = 3) const {
    return test::scene_config(scene, kN, kG, s, kDim, kGh, kGw);
  }
  static constexpr int kN = 600, kG = 12;
  FieldScene scene;
  SceneFrame frame;
};

TEST_F(SemanticFieldScene, FusedFeaturesAndVisibilityMatchTheGeometry) {
  SemanticField field(config(), one_hot_refs());
  ASSERT_TRUE(field.step(frame.frame()).ok());
  const auto out = field.output();
  const auto feat = field.features();
  const auto count = field.valid_views();
  const int k = kN - kG;
  int checked = 0, occluded_checked = 0;
  int per_label[3] = {0, 0, 0};
  for (int i = 0; i < k; ++i) {
    const double p[3] = {out[i], out[kN + i], out[2 * kN + i]};
    const int label = true_label(scene, p);
    if (label < 0) continue;
    int visible = 0, occluded = 0;
    bool clear = true;
    for (int v = 0; v < scene.views() && clear; ++v) {
      const int vis = visibility(scene, v, p, label, kGh, kGw);
      if (vis < 0) clear = false;
      visible += vis == 1;
      const Proj q = project(scene, v, p);
      occluded += vis == 0 && q.u > 0 && q.v > 0 && q.u < scene.width - 1 && q.v < scene.height - 1;
    }
    if (!clear) continue;
    ++checked;
    ++per_label[label];
    EXPECT_EQ(count[i], visible) << "point " << i;
    const double want = visible / (visible + 1e-6);
    for (int c = 0; c < kDim; ++c) {
      EXPECT_NEAR(feat[i * kDim + c], c == label ? want : 0.0, 1e-5)
          << "point " << i << " ch " << c;
    }
    for (int s = 0; s < 3; ++s) {
      EXPECT_NEAR(out[(3 + s) * kN + i], s == label ? 1.0 : 0.0, 1e-5) << "point " << i;
    }
    if (occluded > 0 && label == test::kPlane) {
      // Behind the box in some view: the box's features must not leak in.
      ++occluded_checked;
      EXPECT_EQ(feat[i * kDim + test::kBoxTop], 0.0f);
      EXPECT_EQ(feat[i * kDim + test::kBoxSide], 0.0f);
    }
    // Surface points: the fused distance is the mean depth residual, a few mm at most.
    EXPECT_LT(std::fabs(field.distances()[i]), 0.005f);
  }
  EXPECT_GT(checked, k / 3);
  EXPECT_GT(per_label[test::kPlane], 50);
  EXPECT_GT(per_label[test::kBoxTop], 5);
  EXPECT_GT(per_label[test::kBoxSide], 5);
  EXPECT_GT(occluded_checked, 5);
}

TEST_F(SemanticFieldScene, GripperPointsWeightedByDistanceAndUnseenPointIsZero) {
  SemanticField field(config(), one_hot_refs());
  ASSERT_TRUE(field.step(frame.frame()).ok());
  const auto out = field.output();
  const auto feat = field.features();
  const int k = kN - kG;
  // Gripper points are appended unchanged.
  for (int i = 0; i < kG; ++i) {
    EXPECT_EQ(out[k + i], frame.gripper.x[i]);
    EXPECT_EQ(out[kN + k + i], frame.gripper.y[i]);
    EXPECT_EQ(out[2 * kN + k + i], frame.gripper.z[i]);
  }
  // Point 0 is outside every view: no valid view, distance 1e3, feature and channels 0.
  EXPECT_EQ(field.valid_views()[k], 0);
  EXPECT_EQ(field.distances()[k], 1e3f);
  for (int c = 0; c < kDim; ++c) EXPECT_EQ(feat[k * kDim + c], 0.0f);
  for (int s = 0; s < 3; ++s) EXPECT_EQ(out[(3 + s) * kN + k], 0.0f);
  // The others float 5 cm above the table: valid in every view that sees the table behind
  // them, with weight exp((mu - dist) / mu) < 1 and the valid-view count as denominator.
  const double mu = 0.02;
  int checked = 0;
  for (int g = 1; g < kG; ++g) {
    const int i = k + g;
    const double p[3] = {frame.gripper.x[g], frame.gripper.y[g], frame.gripper.z[g]};
    double wsum = 0, dsum = 0;
    int valid = 0;
    bool clear = true;
    for (int v = 0; v < scene.views(); ++v) {
      const Proj q = project(scene, v, p);
      const double nu = std::floor(q.u + 0.5), nv = std::floor(q.v + 0.5);
      if (nu < 0 || nv < 0 || nu >= scene.width || nv >= scene.height) continue;
      double t;
      const int l = scene.label_at(v, nu, nv, &t);
      const double dist = std::round(t * 1000) / 1000 - q.z;
      if (l != test::kPlane || dist < 0.03) {
        clear = false;  // only the simple case: the table well behind the point
        break;
      }
      const double gx = q.u * (kGw - 1) / (scene.width - 1.0),
                   gy = q.v * (kGh - 1) / (scene.height - 1.0);
      for (int j = 0; j < 2; ++j)
        for (int a = 0; a < 2; ++a) {
          double tt;
          if (scene.label_at(v, (std::floor(gx) + a) * (scene.width - 1.0) / (kGw - 1),
                             (std::floor(gy) + j) * (scene.height - 1.0) / (kGh - 1),
                             &tt) != test::kPlane)
            clear = false;
        }
      ++valid;
      wsum += std::exp(std::min(mu - std::fabs(dist), 0.0) / mu);
      dsum += std::min(std::max(dist, -mu), mu);
    }
    if (!clear || valid == 0) continue;
    ++checked;
    EXPECT_EQ(field.valid_views()[i], valid);
    EXPECT_NEAR(feat[i * kDim + test::kPlane], wsum / (valid + 1e-6), 1e-5);
    EXPECT_LT(feat[i * kDim + test::kPlane], 0.7f);  // weights, not a weight-normalised mean
    EXPECT_NEAR(field.distances()[i], dsum / (valid + 1e-6), 1e-6);
    EXPECT_NEAR(out[3 * kN + i], 1.0f, 1e-6);  // direction is still "plane"
  }
  EXPECT_GE(checked, 3);
}

TEST_F(SemanticFieldScene, SurfaceFilterRemovesPointsOnlyOneViewSees) {
  // A phantom: view 0 reports a patch 6 cm nearer than the table. Its back-projected points
  // float in free space; the other views see the table behind them (dist = +mu each), so
  // their fused distance is about 3 mu / 4 = 15 mm and the 5 mm filter drops them.
  const int u0 = 60, v0 = 70, side = 24;
  for (int y = v0; y < v0 + side; ++y)
    for (int x = u0; x < u0 + side; ++x) {
      auto& d = frame.depth[0][y * scene.width + x];
      if (d > 0) d = static_cast<std::uint16_t>(d - 60);
    }
  const auto off_surface = [&](const SemanticField& f) {
    int n = 0;
    const auto out = f.output();
    for (int i = 0; i < kN - kG; ++i) {
      const double p[3] = {out[i], out[kN + i], out[2 * kN + i]};
      const auto& b = scene.box;
      double d = std::fabs(p[2] - scene.table_z);
      const double dx = std::max({b.min[0] - p[0], 0.0, p[0] - b.max[0]});
      const double dy = std::max({b.min[1] - p[1], 0.0, p[1] - b.max[1]});
      const double dz = std::max({b.min[2] - p[2], 0.0, p[2] - b.max[2]});
      const double inside = std::min({p[0] - b.min[0], b.max[0] - p[0], p[1] - b.min[1],
                                      b.max[1] - p[1], p[2] - b.min[2], b.max[2] - p[2]});
      d = std::min(d, inside > 0 ? inside : std::sqrt(dx * dx + dy * dy + dz * dz));
      n += d > 0.01;
    }
    return n;
  };
  SemanticFieldConfig loose = config();
  loose.surface_threshold = 1.0f;  // effectively no surface filter
  SemanticField unfiltered(loose, one_hot_refs());
  ASSERT_TRUE(unfiltered.step(frame.frame()).ok());
  SemanticField field(config(), one_hot_refs());
  ASSERT_TRUE(field.step(frame.frame()).ok());
  EXPECT_GT(off_surface(unfiltered), 3);  // the phantom reaches FPS without the filter
  EXPECT_EQ(off_surface(field), 0);
  EXPECT_LT(field.stats().surface, unfiltered.stats().surface);
  for (int i = 0; i < kN - kG; ++i) EXPECT_LT(std::fabs(field.distances()[i]), 0.005f);
}

TEST_F(SemanticFieldScene, BitIdenticalAcrossRunsAndBuilders) {
  SemanticField a(config(), one_hot_refs()), b(config(), one_hot_refs());
  ASSERT_TRUE(a.step(frame.frame()).ok());
  const std::vector<float> first(a.output().begin(), a.output().end());
  ASSERT_TRUE(a.step(frame.frame()).ok());
  ASSERT_TRUE(b.step(frame.frame()).ok());
  EXPECT_TRUE(same_bits<float>(first, a.output()));
  EXPECT_TRUE(same_bits(a.output(), b.output()));
  EXPECT_TRUE(same_bits(a.features(), b.features()));
  EXPECT_TRUE(same_bits(a.distances(), b.distances()));
}

TEST_F(SemanticFieldScene, MissingViewEqualsConfigWithoutIt) {
  // View 3 missing this step == a builder configured with views 0..2 only.
  FieldScene three = scene;
  three.eyes.pop_back();
  SceneFrame frame3(three, kGh, kGw, kDim, test::one_hot_labels(kDim));
  frame3.gripper = frame.gripper;
  SemanticField f3(test::scene_config(three, kN, kG, 3, kDim, kGh, kGw), one_hot_refs());
  ASSERT_TRUE(f3.step(frame3.frame()).ok());

  SemanticField f4(config(), one_hot_refs());
  const std::vector<std::uint16_t> saved = frame.depth[3];
  frame.depth[3].clear();  // null depth: missing
  ASSERT_TRUE(f4.step(frame.frame()).ok());
  EXPECT_EQ(f4.stats().missing_views, 1);
  EXPECT_TRUE(same_bits(f3.output(), f4.output()));
  EXPECT_TRUE(same_bits(f3.features(), f4.features()));
  EXPECT_TRUE(same_bits(f3.distances(), f4.distances()));

  // All-zero depth (no reading anywhere) behaves exactly like the missing view.
  frame.depth[3].assign(saved.size(), 0);
  SemanticField fz(config(), one_hot_refs());
  ASSERT_TRUE(fz.step(frame.frame()).ok());
  EXPECT_TRUE(same_bits(f3.output(), fz.output()));
  EXPECT_EQ(fz.stats().missing_views, 0);

  // require_all_views: the step refuses, naming the view, and writes nothing.
  frame.depth[3].clear();
  SemanticFieldConfig strict = config();
  strict.require_all_views = true;
  SemanticField fs(strict, one_hot_refs());
  const StepStatus st = fs.step(frame.frame());
  EXPECT_EQ(st.code, StepCode::kMissingView);
  EXPECT_STREQ(st.detail, "view3");
  for (float x : fs.output()) EXPECT_EQ(x, 0.0f);

  // No view at all.
  for (auto& d : frame.depth) d.clear();
  EXPECT_EQ(f4.step(frame.frame()).code, StepCode::kMissingView);
}

TEST_F(SemanticFieldScene, ZeroDepthPixelsAreNoReading) {
  // Zero a block of view 1: no point comes from it, and points projecting there lose view 1.
  SemanticField field(config(), one_hot_refs());
  for (int y = 0; y < scene.height; ++y)
    for (int x = 0; x < scene.width / 2; ++x) frame.depth[1][y * scene.width + x] = 0;
  ASSERT_TRUE(field.step(frame.frame()).ok());
  const auto out = field.output();
  int checked = 0;
  for (int i = 0; i < kN - kG; ++i) {
    const double p[3] = {out[i], out[kN + i], out[2 * kN + i]};
    const Proj q = project(scene, 1, p);
    const int label = true_label(scene, p);
    if (label < 0 || q.u > scene.width / 2 - 1.5 || q.u < 0 || q.v < 0 || q.v > scene.height - 1)
      continue;
    int visible = 0;
    bool clear = true;
    for (int v = 0; v < scene.views(); ++v) {
      const int vis = visibility(scene, v, p, label, kGh, kGw);
      clear = clear && vis >= 0;
      visible += vis == 1 && v != 1;
    }
    if (!clear) continue;
    ++checked;
    EXPECT_EQ(field.valid_views()[i], visible);
  }
  EXPECT_GT(checked, 10);
  SemanticField full(config(), one_hot_refs());
  SceneFrame fresh(scene, kGh, kGw, kDim, test::one_hot_labels(kDim));
  fresh.gripper = frame.gripper;
  ASSERT_TRUE(full.step(fresh.frame()).ok());
  EXPECT_LT(field.stats().backprojected, full.stats().backprojected);
}

TEST_F(SemanticFieldScene, FloatMetreDepthWithNanInfMatchesZeroReadings) {
  // NaN, +-inf, negative and too-large metres become "no reading" (0), like uint16 zeros.
  std::vector<std::vector<float>> metres(scene.views());
  for (int v = 0; v < scene.views(); ++v) {
    metres[v].resize(frame.depth[v].size());
    for (std::size_t i = 0; i < metres[v].size(); ++i) {
      metres[v][i] = frame.depth[v][i] / 1000.0f;
      const float special[] = {std::numeric_limits<float>::quiet_NaN(),
                               std::numeric_limits<float>::infinity(),
                               -std::numeric_limits<float>::infinity(),
                               -0.5f,
                               70.0f,
                               0.0f};
      if (i % 7 == 3) {
        metres[v][i] = special[(i / 7) % 6];
        frame.depth[v][i] = 0;
      }
    }
  }
  SemanticField a(config(), one_hot_refs()), b(config(), one_hot_refs());
  ASSERT_TRUE(a.step(frame.frame()).ok());
  FieldFrame ff = frame.frame();
  std::vector<FieldViewFrame> views(ff.views.begin(), ff.views.end());
  for (int v = 0; v < scene.views(); ++v) {
    views[v].depth = DepthImageView{};
    views[v].depth_metres = metres[v].data();
  }
  ff.views = views;
  ASSERT_TRUE(b.step(ff).ok());
  EXPECT_TRUE(same_bits(a.output(), b.output()));
  EXPECT_TRUE(same_bits(a.features(), b.features()));
}

TEST_F(SemanticFieldScene, WithoutSemanticsIsTheSameCloud) {
  SemanticField sem(config(), one_hot_refs());
  SemanticField xyz(without_semantics(config()), {});
  FieldFrame ff = frame.frame();
  ASSERT_TRUE(sem.step(ff).ok());
  // No feature grid is needed.
  std::vector<FieldViewFrame> views(ff.views.begin(), ff.views.end());
  for (auto& v : views) v.features = FeatureGridView{};
  ff.views = views;
  ASSERT_TRUE(xyz.step(ff).ok());
  ASSERT_EQ(xyz.output().size(), 3u * kN);
  EXPECT_TRUE(xyz.features().empty());
  EXPECT_TRUE(same_bits(sem.output().subspan(0, 3 * kN), xyz.output()));
  EXPECT_TRUE(same_bits(sem.distances(), xyz.distances()));
}

TEST_F(SemanticFieldScene, RobotExclusionDropsPointsNearTheRobot) {
  // A robot "finger" resting on the table: a dense patch of points 4 cm wide.
  frame.robot = test::Cloud(400);
  for (int i = 0; i < 400; ++i) {
    frame.robot.x[i] = 0.15f + 0.002f * (i % 20);
    frame.robot.y[i] = -0.1f + 0.002f * (i / 20);
    frame.robot.z[i] = 0.035f;
  }
  SemanticField field(config(), one_hot_refs());
  ASSERT_TRUE(field.step(frame.frame()).ok());
  EXPECT_LT(field.stats().after_robot, field.stats().voxels);
  const auto out = field.output();
  for (int i = 0; i < kN - kG; ++i) {
    double best = 1e9;
    for (int j = 0; j < 400; ++j) {
      const double dx = out[i] - frame.robot.x[j], dy = out[kN + i] - frame.robot.y[j],
                   dz = out[2 * kN + i] - frame.robot.z[j];
      best = std::min(best, dx * dx + dy * dy + dz * dz);
    }
    EXPECT_GE(std::sqrt(best), 0.01 - 1e-6) << i;
  }
}

TEST_F(SemanticFieldScene, CandidateCapacityDownSelectsAndCounts) {
  SemanticField full(config(), one_hot_refs());
  ASSERT_TRUE(full.step(frame.frame()).ok());
  const std::int64_t m = full.stats().after_robot;
  EXPECT_EQ(full.stats().frames_over_capacity, 0);
  SemanticFieldConfig small = config();
  small.candidate_capacity = m / 3;
  SemanticField capped(small, one_hot_refs());
  ASSERT_TRUE(capped.step(frame.frame()).ok());
  ASSERT_TRUE(capped.step(frame.frame()).ok());
  EXPECT_EQ(capped.stats().candidates, m / 3);
  EXPECT_EQ(capped.stats().frames_over_capacity, 2);
  EXPECT_EQ(capped.stats().candidates_dropped, 2 * (m - m / 3));
  EXPECT_EQ(capped.stats().steps, 2);
}

TEST_F(SemanticFieldScene, ZeroAllocationsOverHundredSteps) {
  SemanticField field(config(), one_hot_refs());
  FieldFrame ff = frame.frame();
  ASSERT_TRUE(field.step(ff).ok());
  test::AllocCounter allocs;
  for (int i = 0; i < 100; ++i) {
    frame.gripper.z[1] = 0.08f + 0.001f * i;  // a changing frame
    ASSERT_TRUE(field.step(ff).ok());
  }
  EXPECT_EQ(allocs.allocations(), 0u);
  EXPECT_EQ(field.stats().steps, 101);
}

TEST_F(SemanticFieldScene, ShortFrameAndNoPoints) {
  // More object points than surface candidates: FPS repeats the first one; counted.
  SemanticFieldConfig c = config();
  c.voxel_size = 0.1f;
  c.num_points = 400;
  c.candidate_capacity = 400;
  SemanticField field(c, one_hot_refs());
  ASSERT_TRUE(field.step(frame.frame()).ok());
  EXPECT_LT(field.stats().surface, c.num_object_points());
  EXPECT_EQ(field.stats().short_frames, 1);
  // Every depth zero: nothing survives.
  for (auto& d : frame.depth) std::fill(d.begin(), d.end(), 0);
  const StepStatus st = field.step(frame.frame());
  EXPECT_EQ(st.code, StepCode::kNoValidPoints);
  EXPECT_EQ(field.stats().failed_steps, 1);
}

TEST_F(SemanticFieldScene, BadFrameInputsAreStatusesNamingTheInput) {
  SemanticField field(config(), one_hot_refs());
  {
    FieldFrame ff = frame.frame();
    std::vector<FieldViewFrame> views(ff.views.begin(), ff.views.end());
    views[2].features.w = kGw + 1;  // wrong feature grid size
    ff.views = views;
    const StepStatus st = field.step(ff);
    EXPECT_EQ(st.code, StepCode::kBadInput);
    EXPECT_STREQ(st.detail, "view2");
    views[2].features.w = kGw;
    views[1].depth.width = scene.width - 1;  // wrong depth size
    EXPECT_STREQ(field.step(ff).detail, "view1");
    views[1].depth.width = scene.width;
    views[0].camera = nullptr;
    EXPECT_STREQ(field.step(ff).detail, "view0");
  }
  frame.gripper.x[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(field.step(frame.frame()).code, StepCode::kNonFiniteInput);
  frame.gripper = test::Cloud(kG - 1);
  EXPECT_EQ(field.step(frame.frame()).code, StepCode::kBadInput);
  frame.gripper = test::Cloud(kG);
  frame.robot = test::Cloud(5000);  // over robot_cloud_capacity
  EXPECT_EQ(field.step(frame.frame()).code, StepCode::kBadInput);
  frame.robot = test::Cloud(3);
  frame.robot.z[2] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(field.step(frame.frame()).code, StepCode::kNonFiniteInput);
  EXPECT_EQ(field.stats().steps, 0);
  EXPECT_EQ(field.stats().failed_steps, 7);
}

std::string init_error(const SemanticFieldConfig& c, std::span<const float> refs) {
  try {
    SemanticField f(c, refs);
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

TEST_F(SemanticFieldScene, InitErrorsNameTheField) {
  const std::vector<float> refs = one_hot_refs();
  EXPECT_EQ(init_error(config(), refs), "");
  EXPECT_NE(init_error(config(), std::span<const float>(refs).subspan(1)).find("S x D = 3 x 4"),
            std::string::npos);
  std::vector<float> nan_refs = refs;
  nan_refs[5] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(init_error(config(), nan_refs).find("descriptor 1"), std::string::npos);
  struct Case {
    void (*edit)(SemanticFieldConfig&);
    const char* needle;
  };
  const Case cases[] = {
      {[](SemanticFieldConfig& c) { c.views.push_back("view0"); }, "views names 'view0' twice"},
      {[](SemanticFieldConfig& c) { c.views.clear(); }, "views must name"},
      {[](SemanticFieldConfig& c) { c.voxel_size = 0; }, "voxel_size"},
      {[](SemanticFieldConfig& c) { c.mu = -1; }, "mu"},
      {[](SemanticFieldConfig& c) { c.num_gripper_points = c.num_points; }, "num_gripper_points"},
      {[](SemanticFieldConfig& c) { c.workspace.max[1] = c.workspace.min[1]; }, "workspace"},
      {[](SemanticFieldConfig& c) { c.feature_dim = 0; }, "feature_dim"},
      {[](SemanticFieldConfig& c) { c.candidate_capacity = 10; }, "candidate_capacity"},
      {[](SemanticFieldConfig& c) { c.image_width = 0; }, "image_width"},
      {[](SemanticFieldConfig& c) { c.surface_threshold = NAN; }, "surface_threshold"},
  };
  for (const Case& k : cases) {
    SemanticFieldConfig c = config();
    k.edit(c);
    const std::string e = init_error(c, refs);
    EXPECT_NE(e.find("semantic field config: "), std::string::npos) << e;
    EXPECT_NE(e.find(k.needle), std::string::npos) << e << " / wanted " << k.needle;
  }
}

class FixedShapeBackbone final : public FeatureBackbone {
 public:
  explicit FixedShapeBackbone(BackboneShape s) : s_(s) {}
  const char* name() const override { return "fixed"; }
  BackboneShape shape() const override { return s_; }
  StepStatus compute(const BackboneInput&, FeatureGridSpan) override { return {}; }

 private:
  BackboneShape s_;
};

TEST_F(SemanticFieldScene, BackboneShapeIsCheckedAtInit) {
  SemanticField field(config(), one_hot_refs());
  EXPECT_NO_THROW(
      field.check_backbone(FixedShapeBackbone({scene.height, scene.width, kGh, kGw, kDim})));
  try {
    field.check_backbone(FixedShapeBackbone({scene.height, scene.width, kGh, kGw + 1, kDim}));
    ADD_FAILURE();
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("backbone 'fixed' makes (24, 33, 4) feature grids"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(
      field.check_backbone(FixedShapeBackbone({scene.height + 2, scene.width, kGh, kGw, kDim})),
      InitError);
}

TEST(SemanticFieldArena, OneArenaWithOverlaidScratch) {
  const SemanticField field(hang_mug_field_config(), std::vector<float>(3 * 1024, 1.0f));
  const ArenaPlan& plan = field.plan();
  EXPECT_EQ(field.arena_bytes(), plan.total_bytes());
  // Stage buffers with disjoint lifetimes share bytes: the back-projection scratch and the
  // voxel sort scratch, the robot hash grid and the FPS scratch, ...
  EXPECT_LT(plan.scratch_high_water(), plan.scratch_unshared_bytes());
  const std::string report = plan.report();
  for (const char* name : {"field.output", "field.features", "field.voxel_scratch",
                           "field.robot_hash_grid", "field.fps_scratch"}) {
    EXPECT_NE(report.find(name), std::string::npos) << name;
  }
  // Output and features persist: (3 + S) x N and N x D floats.
  EXPECT_GE(plan.persistent_bytes(), (6u * 4000 + 4000u * 1024) * sizeof(float));
}

TEST(SemanticFieldConfig, PresetsAreTheAuthorsValues) {
  const SemanticFieldConfig mug = hang_mug_field_config();
  EXPECT_EQ(mug.num_points, 4000);
  EXPECT_EQ(mug.num_gripper_points, 400);
  EXPECT_EQ(mug.num_semantic, 3);
  EXPECT_EQ(mug.views.size(), 4u);
  EXPECT_FLOAT_EQ(mug.voxel_size, 0.002f);
  EXPECT_FLOAT_EQ(mug.robot_exclusion_radius, 0.01f);
  EXPECT_FLOAT_EQ(mug.surface_threshold, 0.005f);
  EXPECT_FLOAT_EQ(mug.mu, 0.02f);
  EXPECT_FLOAT_EQ(mug.workspace.max[1], 0.5f);
  const SemanticFieldConfig pencil = pencil_field_config();
  EXPECT_EQ(pencil.num_points, 1000);
  EXPECT_EQ(pencil.num_gripper_points, 100);
  EXPECT_EQ(pencil.num_semantic, 1);
  EXPECT_FLOAT_EQ(pencil.workspace.max[1], 0.3f);
  EXPECT_EQ(without_semantics(pencil).output_channels(), 3);
  EXPECT_NO_THROW(mug.validate());
  EXPECT_NO_THROW(pencil.validate());
}

}  // namespace
}  // namespace gendp
