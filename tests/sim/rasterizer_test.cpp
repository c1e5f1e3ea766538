#include "sim_bullet/rasterizer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "core/camera_model.h"
#include "core/init_error.h"
#include "kernels/backproject.h"
#include "sim_bullet/camera_rig.h"
#include "sim_bullet/triangle_mesh.h"

namespace gendp::sim {
namespace {

constexpr std::uint16_t kTableLabel = 1, kBoxLabel = 2, kSphereLabel = 3;

struct Points {
  std::vector<float> x, y, z;
  std::vector<std::uint8_t> valid;
};

// Back-projects a rendered depth image with the foundation's kernel, using the camera's own
// recorded intrinsics and the inverse of its recorded extrinsic.
Points backproject_view(const CameraModel& cam, const std::vector<std::uint16_t>& depth) {
  kernels::BackprojectParams bp;
  bp.width = cam.width;
  bp.height = cam.height;
  bp.intrinsics = cam.intrinsics;
  const RigidTransform c2w = cam.camera_in_world();
  for (int i = 0; i < 9; ++i) bp.cam_to_world.r[i] = static_cast<float>(c2w.r[i]);
  for (int i = 0; i < 3; ++i) bp.cam_to_world.t[i] = static_cast<float>(c2w.t[i]);
  for (int i = 0; i < 3; ++i) bp.workspace.min[i] = -100, bp.workspace.max[i] = 100;
  const std::size_t n = depth.size();
  Points p{std::vector<float>(n), std::vector<float>(n), std::vector<float>(n),
           std::vector<std::uint8_t>(n)};
  kernels::backproject_ref(bp, depth.data(), p.x.data(), p.y.data(), p.z.data(), p.valid.data());
  return p;
}

// Table (top face z = 0, 2 x 2 m), a 10 cm box standing on it, a sphere of radius 5 cm.
struct TestScene {
  TriangleMesh table = make_box({1.0, 1.0, 0.02}, 13, Material{});
  TriangleMesh box =
      make_box({0.05, 0.04, 0.05}, 9, Material{{200, 50, 50}, {}, Pattern::kChecker, 0.02f});
  TriangleMesh sphere =
      make_sphere(0.05, 48, 96, 5, Material{{50, 200, 50}, {}, Pattern::kSolid, 0.01f});
  Vec3 box_centre = {0.12, -0.05, 0.05};
  Vec3 sphere_centre = {-0.1, 0.15, 0.08};
  Scene scene;
  TestScene() {
    scene.objects.push_back({&table, RigidTransform::translation({0, 0, -0.02}), kTableLabel});
    scene.objects.push_back({&box, RigidTransform::translation(box_centre), kBoxLabel});
    scene.objects.push_back({&sphere, RigidTransform::translation(sphere_centre), kSphereLabel});
  }
};

double box_surface_distance(const Vec3& p, const Vec3& c, const Vec3& h) {
  double outside = 0, inside = -1e9;
  for (int k = 0; k < 3; ++k) {
    const double d = std::fabs(p[k] - c[k]) - h[k];
    outside += std::max(d, 0.0) * std::max(d, 0.0);
    inside = std::max(inside, d);
  }
  return outside > 0 ? std::sqrt(outside) : std::fabs(inside);
}

TEST(Rasterizer, DepthBackProjectsOntoTheTrueSurfacesWithinOneMillimetre) {
  TestScene ts;
  ASSERT_NO_THROW(ts.table.validate("table"));
  ASSERT_NO_THROW(ts.box.validate("box"));
  ASSERT_NO_THROW(ts.sphere.validate("sphere"));
  Rasterizer raster({});
  double worst[4] = {0, 0, 0, 0};
  std::int64_t counts[4] = {0, 0, 0, 0};
  for (const CameraModel& cam : make_camera_rig()) {
    RenderedView view(cam.height, cam.width);
    raster.render(ts.scene, cam, Lighting{}, view.outputs());
    const Points p = backproject_view(cam, view.depth_mm);
    for (std::size_t i = 0; i < view.depth_mm.size(); ++i) {
      if (!p.valid[i]) continue;
      const Vec3 q = {p.x[i], p.y[i], p.z[i]};
      const int label = view.instance[i];
      double err = 0;
      if (label == kTableLabel) err = std::fabs(q[2]);
      if (label == kBoxLabel) err = box_surface_distance(q, ts.box_centre, {0.05, 0.04, 0.05});
      if (label == kSphereLabel) {
        const double d = std::hypot(q[0] - ts.sphere_centre[0], q[1] - ts.sphere_centre[1],
                                    q[2] - ts.sphere_centre[2]);
        err = std::fabs(d - 0.05);
      }
      worst[label] = std::max(worst[label], err);
      ++counts[label];
    }
  }
  for (int l = 1; l <= 3; ++l) {
    EXPECT_GT(counts[l], 1000) << "label " << l << " barely visible";
    EXPECT_LT(worst[l], 1e-3) << "label " << l;
  }
  RecordProperty("worst_table_mm", std::to_string(worst[1] * 1e3));
  RecordProperty("worst_box_mm", std::to_string(worst[2] * 1e3));
  RecordProperty("worst_sphere_mm", std::to_string(worst[3] * 1e3));
}

TEST(Rasterizer, LabelsMatchTheProjectedObjectsAndDepthMatchesProjection) {
  TestScene ts;
  Rasterizer raster({});
  for (const CameraModel& cam : make_camera_rig()) {
    RenderedView view(cam.height, cam.width);
    raster.render(ts.scene, cam, Lighting{}, view.outputs());
    // The sphere's centre projects inside its silhouette.
    const auto c = cam.project(ts.sphere_centre);
    const int u = static_cast<int>(std::lround(c[0])), v = static_cast<int>(std::lround(c[1]));
    ASSERT_TRUE(u >= 0 && u < cam.width && v >= 0 && v < cam.height) << cam.name;
    const std::size_t i = std::size_t(v) * cam.width + u;
    EXPECT_EQ(view.instance[i], kSphereLabel) << cam.name;
    EXPECT_EQ(view.part[i], 5) << cam.name;
    // The box's top-face centre projects onto the box; the depth at that pixel is where the
    // pixel's ray (from the recorded K and extrinsic, computed here in double) meets the
    // plane z = 0.1, to within the mm quantisation.
    const Vec3 top = {ts.box_centre[0], ts.box_centre[1], 0.1};
    const auto t = cam.project(top);
    const int tu = static_cast<int>(std::lround(t[0])), tv = static_cast<int>(std::lround(t[1]));
    const std::size_t ti = std::size_t(tv) * cam.width + tu;
    EXPECT_EQ(view.instance[ti], kBoxLabel) << cam.name;
    EXPECT_EQ(view.part[ti], 9) << cam.name;
    const RigidTransform c2w = cam.camera_in_world();
    const Vec3 ray = c2w.rotate({(tu - cam.intrinsics.cx) / cam.intrinsics.fx,
                                 (tv - cam.intrinsics.cy) / cam.intrinsics.fy, 1.0});
    const double expected_z = (0.1 - c2w.t[2]) / ray[2];  // ray has camera z = 1
    EXPECT_NEAR(view.depth_mm[ti] * 1e-3, expected_z, 0.6e-3) << cam.name;
    EXPECT_NEAR(t[2], expected_z, 0.01) << cam.name;
    // Nothing rendered where nothing is: the label images are 0 exactly where depth is 0
    // (all geometry is within max range here).
    for (std::size_t k = 0; k < view.depth_mm.size(); ++k)
      ASSERT_EQ(view.depth_mm[k] == 0, view.instance[k] == 0) << cam.name << " pixel " << k;
  }
}

TEST(Rasterizer, RendersAreBitIdenticalAcrossRunsAndInstances) {
  TestScene ts;
  RasterizerConfig cfg;
  cfg.depth_noise.enabled = true;
  cfg.depth_noise.seed = 7;
  cfg.depth_noise.dropout = 0.01f;
  Rasterizer a(cfg), b(cfg);
  const auto cams = make_camera_rig();
  for (std::size_t v = 0; v < cams.size(); ++v) {
    RenderedView x(240, 320), y(240, 320), z(240, 320);
    a.render(ts.scene, cams[v], Lighting{}, x.outputs(), v);
    a.render(ts.scene, cams[v], Lighting{}, y.outputs(), v);
    b.render(ts.scene, cams[v], Lighting{}, z.outputs(), v);
    EXPECT_EQ(x.rgb, y.rgb);
    EXPECT_EQ(x.depth_mm, y.depth_mm);
    EXPECT_EQ(x.part, y.part);
    EXPECT_EQ(x.instance, y.instance);
    EXPECT_EQ(x.rgb, z.rgb);
    EXPECT_EQ(x.depth_mm, z.depth_mm);
    // Another noise stream gives other noise.
    RenderedView w(240, 320);
    a.render(ts.scene, cams[v], Lighting{}, w.outputs(), v + 100);
    EXPECT_NE(x.depth_mm, w.depth_mm);
    EXPECT_EQ(x.instance, w.instance);
  }
}

TEST(Rasterizer, DepthNoiseHasTheConfiguredSpread) {
  TestScene ts;
  RasterizerConfig clean_cfg, noisy_cfg;
  noisy_cfg.depth_noise.enabled = true;
  noisy_cfg.depth_noise.seed = 3;
  noisy_cfg.depth_noise.sigma_base_m = 0.002f;
  noisy_cfg.depth_noise.sigma_quadratic = 0.0f;
  noisy_cfg.depth_noise.dropout = 0.05f;
  Rasterizer clean(clean_cfg), noisy(noisy_cfg);
  const CameraModel cam = make_camera_rig()[2];
  RenderedView a(240, 320), b(240, 320);
  clean.render(ts.scene, cam, Lighting{}, a.outputs());
  noisy.render(ts.scene, cam, Lighting{}, b.outputs());
  double sum2 = 0;
  std::int64_t n = 0, dropped = 0, hit = 0;
  for (std::size_t i = 0; i < a.depth_mm.size(); ++i) {
    if (a.depth_mm[i] == 0) continue;
    ++hit;
    if (b.depth_mm[i] == 0) {
      ++dropped;
      continue;
    }
    const double d = double(b.depth_mm[i]) - a.depth_mm[i];
    sum2 += d * d;
    ++n;
  }
  const double sigma_mm = std::sqrt(sum2 / n);
  EXPECT_NEAR(sigma_mm, 2.0, 0.15);  // quantisation adds ~1/12 mm^2
  EXPECT_NEAR(double(dropped) / hit, 0.05, 0.01);
}

// A camera at the world origin looking down +z (world = camera frame).
CameraModel identity_camera(int h, int w) {
  CameraModel cam;
  cam.name = "identity";
  cam.height = h;
  cam.width = w;
  cam.intrinsics = {200.0f, 200.0f, 0.5f * (w - 1), 0.5f * (h - 1)};
  return cam;
}

TEST(Rasterizer, SharedEdgesAndVerticesCoverEachPixelCentreExactlyOnce) {
  // A grid of triangles facing the camera whose vertices sit exactly on pixel centres, so
  // every shared edge and vertex passes through pixel centres: the top-left rule must give
  // each centre to exactly one triangle, and the rectangle [u0, u1) x [v0, v1) is covered.
  const CameraModel cam = identity_camera(60, 80);
  const double z = 1.0;
  const int u0 = 7, v0 = 5, step = 5;
  TriangleMesh grid;
  grid.materials.push_back(Material{});
  auto to_cam = [&](double u, double v) -> std::array<float, 3> {
    return {static_cast<float>((u - cam.intrinsics.cx) * z / cam.intrinsics.fx),
            static_cast<float>((v - cam.intrinsics.cy) * z / cam.intrinsics.fy),
            static_cast<float>(z)};
  };
  const int nx = 12, ny = 8;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) grid.positions.push_back(to_cam(u0 + i * step, v0 + j * step));
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      // Facing the camera (normal towards -z): (a, c, b) in image orientation.
      grid.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      grid.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
      grid.part.insert(grid.part.end(), {1, 2});
      grid.material.insert(grid.material.end(), {0, 0});
    }
  grid.validate("grid");
  Scene scene;
  scene.objects.push_back({&grid, RigidTransform{}, 1});
  RasterizerConfig cfg;
  cfg.height = cam.height;
  cfg.width = cam.width;
  Rasterizer raster(cfg);
  RenderedView view(cam.height, cam.width);
  raster.render(scene, cam, Lighting{}, view.outputs());
  const auto& st = raster.last_stats();
  EXPECT_EQ(st.culled, 0);
  EXPECT_EQ(st.fragments, st.pixels_hit);  // no pixel centre covered twice
  EXPECT_EQ(st.pixels_hit, std::int64_t(nx * step) * (ny * step));
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const bool inside = u >= u0 && u < u0 + nx * step && v >= v0 && v < v0 + ny * step;
      ASSERT_EQ(view.instance[std::size_t(v) * cam.width + u] == 1, inside) << u << "," << v;
    }
  // Flipping the winding turns the grid away from the camera: everything is culled.
  for (auto& t : grid.triangles) std::swap(t[1], t[2]);
  raster.render(scene, cam, Lighting{}, view.outputs());
  EXPECT_EQ(raster.last_stats().pixels_hit, 0);
  EXPECT_EQ(raster.last_stats().culled, std::int64_t(grid.triangle_count()));
}

TEST(Rasterizer, ClipsGeometryCrossingTheNearPlane) {
  // A low camera over a 2 x 2 m table: part of the table is behind the camera.
  TestScene ts;
  CameraModel cam = identity_camera(240, 320);
  cam.world_in_camera = look_at({0.0, -0.9, 0.12}, {0.0, 0.2, 0.0});
  Rasterizer raster({});
  RenderedView view(240, 320);
  raster.render(ts.scene, cam, Lighting{}, view.outputs());
  EXPECT_GT(raster.last_stats().clipped, 0);
  const Points p = backproject_view(cam, view.depth_mm);
  std::int64_t n = 0;
  for (std::size_t i = 0; i < view.depth_mm.size(); ++i)
    if (p.valid[i] && view.instance[i] == kTableLabel) {
      ++n;
      ASSERT_LT(std::fabs(p.z[i]), 1e-3) << "pixel " << i;
    }
  EXPECT_GT(n, 20000);
}

TEST(Rasterizer, DepthBeyondMaxRangeReadsZeroButIsStillLabelled) {
  TriangleMesh wall = make_box({8.0, 8.0, 0.01}, 4, Material{});
  Scene scene;
  scene.objects.push_back({&wall, RigidTransform::translation({0, 0, 4.0}), 9});
  RasterizerConfig cfg;
  cfg.max_depth_m = 3.0;
  Rasterizer raster(cfg);
  RenderedView view(240, 320);
  raster.render(scene, identity_camera(240, 320), Lighting{}, view.outputs());
  EXPECT_EQ(raster.last_stats().pixels_hit, 240 * 320);
  EXPECT_TRUE(
      std::all_of(view.depth_mm.begin(), view.depth_mm.end(), [](auto d) { return d == 0; }));
  EXPECT_TRUE(
      std::all_of(view.instance.begin(), view.instance.end(), [](auto l) { return l == 9; }));
}

TEST(Rasterizer, LambertShadingAndPatterns) {
  // A face turned to the light is brighter than one turned away; a checker shows both colours.
  TriangleMesh box = make_box({0.05, 0.05, 0.05}, 1,
                              Material{{200, 200, 200}, {20, 20, 20}, Pattern::kChecker, 0.02f});
  Scene scene;
  scene.objects.push_back({&box, RigidTransform::translation({0, 0, 0.05}), 1});
  CameraModel cam = make_camera_rig()[2];
  Lighting light;
  light.direction_to_light = {0, 0, 1};
  Rasterizer raster({});
  RenderedView view(240, 320);
  raster.render(scene, cam, light, view.outputs());
  int bright = 0, dark = 0;
  for (std::size_t i = 0; i < view.instance.size(); ++i) {
    if (!view.instance[i]) continue;
    const int g = view.rgb[i * 3 + 1];
    if (g > 150) ++bright;
    if (g < 40) ++dark;
  }
  EXPECT_GT(bright, 100);
  EXPECT_GT(dark, 100);
}

TEST(Rasterizer, NonFinitePosesDrawNothing) {
  TestScene ts;
  ts.scene.objects[2].pose.t[0] = std::numeric_limits<double>::quiet_NaN();
  ts.scene.objects[1].pose.r[4] = std::numeric_limits<double>::infinity();
  Rasterizer raster({});
  RenderedView view(240, 320);
  raster.render(ts.scene, make_camera_rig()[0], Lighting{}, view.outputs());
  for (auto l : view.instance) ASSERT_TRUE(l == 0 || l == kTableLabel);
  EXPECT_GT(raster.last_stats().pixels_hit, 1000);
}

TEST(Rasterizer, RejectsBadConfigAndMismatchedCameras) {
  RasterizerConfig cfg;
  cfg.width = 0;
  EXPECT_THROW(Rasterizer{cfg}, InitError);
  cfg = {};
  cfg.near_m = -1;
  EXPECT_THROW(Rasterizer{cfg}, InitError);
  cfg = {};
  cfg.depth_noise.dropout = 1.0f;
  EXPECT_THROW(Rasterizer{cfg}, InitError);
  Rasterizer raster({});
  Scene scene;
  RenderedView view(240, 320);
  try {
    raster.render(scene, identity_camera(480, 640), Lighting{}, view.outputs());
    FAIL() << "expected InitError";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("identity"), std::string::npos) << e.what();
  }
}

TEST(CameraRig, SpecViewsWithHalfResolutionIntrinsicsAimedAtTheTarget) {
  CameraRigConfig cfg;
  const auto cams = make_camera_rig(cfg);
  ASSERT_EQ(cams.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const CameraModel& c = cams[i];
    EXPECT_EQ(c.name, kSpecViewNames[i]);
    EXPECT_EQ(c.height, 240);
    EXPECT_EQ(c.width, 320);
    const auto k = c.intrinsic_matrix();
    EXPECT_DOUBLE_EQ(k[0], cfg.full_fx * 0.5);
    EXPECT_DOUBLE_EQ(k[2], cfg.full_cx * 0.5);
    EXPECT_DOUBLE_EQ(k[4], cfg.full_fy * 0.5);
    EXPECT_DOUBLE_EQ(k[5], cfg.full_cy * 0.5);
    EXPECT_EQ(k[8], 1.0);
    EXPECT_EQ(k[1], 0.0);
    EXPECT_EQ(k[6], 0.0);
    // The target projects onto the principal point, in front of the camera.
    const auto t = c.project(cfg.target);
    EXPECT_NEAR(t[0], c.intrinsics.cx, 1e-6);
    EXPECT_NEAR(t[1], c.intrinsics.cy, 1e-6);
    EXPECT_GT(t[2], 0.5);
    // Extrinsic: row-major world-in-camera, rotation orthonormal, last row 0 0 0 1, its
    // inverse puts the camera at the designed position.
    const auto e = c.extrinsic_matrix();
    EXPECT_EQ(e[12], 0.0);
    EXPECT_EQ(e[15], 1.0);
    const RigidTransform w = c.camera_in_world();
    const double az =
        (i % 2 == 0 ? 1 : -1) * (i < 2 ? cfg.bottom_azimuth_deg : cfg.top_azimuth_deg) * M_PI / 180;
    EXPECT_NEAR(w.t[0], cfg.target[0] + cfg.radius * std::cos(az), 1e-9);
    EXPECT_NEAR(w.t[1], cfg.target[1] + cfg.radius * std::sin(az), 1e-9);
    EXPECT_NEAR(w.t[2], i < 2 ? cfg.bottom_height : cfg.top_height, 1e-9);
    // The semantic field's camera model accepts the recorded matrices as they are.
    EXPECT_EQ(gendp::camera_matrices_error(c.name, k, e), "");
    // K is that of the rendered 240 x 320 image (the recording is already resized): read back
    // with resize_ratio 1 it is unchanged, and the full-resolution rig's K read back with the
    // spec's ratio 0.5 gives the same numbers.
    const gendp::CameraModel fm = gendp::CameraModel::make(c.name, k, e, 320, 240, 1.0);
    EXPECT_FLOAT_EQ(fm.intrinsics.fx, c.intrinsics.fx);
    EXPECT_FLOAT_EQ(fm.intrinsics.cx, c.intrinsics.cx);
    CameraRigConfig full_cfg = cfg;
    full_cfg.resize_ratio = 1.0;
    const CameraModel full = make_camera_rig(full_cfg)[i];
    const gendp::CameraModel fr =
        gendp::CameraModel::make(c.name, full.intrinsic_matrix(), e, 640, 480, 0.5);
    EXPECT_FLOAT_EQ(fr.intrinsics.fx, c.intrinsics.fx);
    EXPECT_FLOAT_EQ(fr.intrinsics.fy, c.intrinsics.fy);
    EXPECT_FLOAT_EQ(fr.intrinsics.cx, c.intrinsics.cx);
    EXPECT_FLOAT_EQ(fr.intrinsics.cy, c.intrinsics.cy);
    // World up appears as image up (negative v) for a point above the target.
    const auto up = c.project({cfg.target[0], cfg.target[1], cfg.target[2] + 0.1});
    EXPECT_LT(up[1], t[1]);
  }
  // Left views sit on +y, right views on -y.
  EXPECT_GT(cams[0].camera_in_world().t[1], cams[1].camera_in_world().t[1]);
  cfg.resize_ratio = 1.0;
  EXPECT_EQ(make_camera_rig(cfg)[0].width, 640);
  cfg.radius = 0;
  EXPECT_THROW(make_camera_rig(cfg), InitError);
}

TEST(CameraRig, AroundRigPutsTheTopPairOnTheRobotsSide) {
  const auto front = make_camera_rig(camera_rig_preset("front"));
  const auto around = make_camera_rig(camera_rig_preset("around"));
  const CameraRigConfig def;
  ASSERT_EQ(around.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(around[i].name, front[i].name);
    const RigidTransform a = around[i].camera_in_world(),
                         f = make_camera_rig(def)[i].camera_in_world();
    if (i < 2) {  // bottom pair unchanged, bit for bit
      EXPECT_EQ(around[i].extrinsic_matrix(), front[i].extrinsic_matrix());
      EXPECT_EQ(front[i].extrinsic_matrix(), make_camera_rig(def)[i].extrinsic_matrix());
    } else {  // top pair: behind the workspace centre seen from +x, same side in y and height
      EXPECT_GT(f.t[0], def.target[0]);
      EXPECT_LT(a.t[0], def.target[0] - 0.3);
      EXPECT_EQ(a.t[1] > def.target[1], f.t[1] > def.target[1]);
      EXPECT_NEAR(a.t[2], def.top_height, 1e-9);
      // Aimed at the top pair's target, between the mugs' area and the tree.
      const Vec3 aim = camera_rig_preset("around").top_target;
      EXPECT_LT(aim[1], def.target[1]);
      const auto t = around[i].project(aim);
      EXPECT_NEAR(t[0], around[i].intrinsics.cx, 1e-6);
      EXPECT_NEAR(t[1], around[i].intrinsics.cy, 1e-6);
    }
  }
  try {
    camera_rig_preset("ring");
    FAIL() << "unknown rig accepted";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("'ring'"), std::string::npos) << e.what();
  }
  CameraRigConfig bad;
  bad.top_azimuth_deg = std::nan("");
  EXPECT_THROW(make_camera_rig(bad), InitError);
}

TEST(CameraRig, HalfResolutionRenderEqualsEverySecondPixelOfTheFullRender) {
  // The spec resizes 480 x 640 by 0.5 with nearest neighbour; rendering at 240 x 320 with the
  // scaled intrinsics must give the same depth as picking pixel (2u, 2v) of the full render.
  TestScene ts;
  CameraRigConfig full_cfg;
  full_cfg.resize_ratio = 1.0;
  const CameraModel full = make_camera_rig(full_cfg)[0];
  const CameraModel half = make_camera_rig()[0];
  RasterizerConfig fc;
  fc.height = 480;
  fc.width = 640;
  Rasterizer rf(fc), rh({});
  RenderedView vf(480, 640), vh(240, 320);
  rf.render(ts.scene, full, Lighting{}, vf.outputs());
  rh.render(ts.scene, half, Lighting{}, vh.outputs());
  std::int64_t differ = 0;
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u) {
      const auto a = vh.depth_mm[std::size_t(v) * 320 + u];
      const auto b = vf.depth_mm[std::size_t(2 * v) * 640 + 2 * u];
      if (std::abs(int(a) - int(b)) > 1) ++differ;
    }
  EXPECT_LE(differ, 50);  // only silhouette pixels may flip (float rounding at an edge)
}

TEST(TriangleMesh, BuildersAreClosedAndOutwardFacing) {
  const double pi = M_PI;
  const TriangleMesh box = make_box({0.1, 0.2, 0.3}, 1, Material{});
  EXPECT_NEAR(mesh_volume(box).volume, 0.2 * 0.4 * 0.6, 1e-6);
  const TriangleMesh s = make_sphere(0.1, 32, 64, 1, Material{});
  EXPECT_NEAR(mesh_volume(s).volume, 4.0 / 3 * pi * 1e-3, 2e-5);
  const TriangleMesh t =
      make_swept_tube({{0, 0, 0}, {0.1, 0, 0}, {0.2, 0.05, 0}}, 0.01, 24, 1, Material{});
  EXPECT_GT(mesh_volume(t).volume, 0.9 * pi * 1e-4 * (0.1 + std::hypot(0.1, 0.05)) * 0.95);
  LatheProfile cup;  // hollow cylinder: out 5 cm, in 4 cm, 10 cm tall, 1 cm bottom
  cup.points = {{0.05, 0}, {0.05, 0.1}, {0.04, 0.1}, {0.04, 0.01}};
  cup.labels = {1, 2, 1};
  const TriangleMesh c = make_lathe(cup, 128, Material{});
  const double expect = pi * (0.05 * 0.05 * 0.1 - 0.04 * 0.04 * 0.09);
  EXPECT_NEAR(mesh_volume(c).volume, expect, 0.01 * expect);
  EXPECT_NO_THROW(c.validate("cup"));
}

}  // namespace
}  // namespace gendp::sim
