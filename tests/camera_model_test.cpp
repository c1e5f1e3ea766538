#include "core/camera_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/init_error.h"
#include "kernels/backproject.h"
#include "kernels/project_points.h"
#include "tests/support/field_scene.h"

namespace gendp {
namespace {

std::string error_of(const Matrix3Rows& k, const Matrix4Rows& t, double ratio = 1.0) {
  try {
    CameraModel::make("left_top_view", k, t, 640, 480, ratio);
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

const Matrix3Rows kK = {600, 0, 320, 0, 610, 240, 0, 0, 1};

Matrix4Rows rotation_z(double angle, double tx, double ty, double tz) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c, -s, 0, tx, s, c, 0, ty, 0, 0, 1, tz, 0, 0, 0, 1};
}

TEST(CameraModel, ConvertsAndInverts) {
  const Matrix4Rows t = rotation_z(0.3, 0.1, -0.2, 0.7);
  const CameraModel c = CameraModel::make("v", kK, t, 640, 480);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_FLOAT_EQ(c.intrinsics.fx, 600);
  EXPECT_FLOAT_EQ(c.intrinsics.fy, 610);
  EXPECT_FLOAT_EQ(c.intrinsics.cx, 320);
  EXPECT_FLOAT_EQ(c.intrinsics.cy, 240);
  // world_to_camera is the recorded matrix; camera_to_world composes with it to identity.
  for (int i = 0; i < 3; ++i) {
    EXPECT_FLOAT_EQ(c.world_to_camera.t[i], static_cast<float>(t[i * 4 + 3]));
    for (int j = 0; j < 3; ++j) {
      EXPECT_FLOAT_EQ(c.world_to_camera.r[i * 3 + j], static_cast<float>(t[i * 4 + j]));
      double m = 0;
      for (int a = 0; a < 3; ++a)
        m += c.camera_to_world.r[i * 3 + a] * c.world_to_camera.r[a * 3 + j];
      EXPECT_NEAR(m, i == j ? 1.0 : 0.0, 1e-6);
    }
  }
  // A world point through world->camera then camera->world comes back.
  const float p[3] = {0.2f, -0.4f, 1.1f};
  float q[3], r[3];
  for (int i = 0; i < 3; ++i) {
    q[i] = c.world_to_camera.t[i];
    for (int a = 0; a < 3; ++a) q[i] += c.world_to_camera.r[i * 3 + a] * p[a];
  }
  for (int i = 0; i < 3; ++i) {
    r[i] = c.camera_to_world.t[i];
    for (int a = 0; a < 3; ++a) r[i] += c.camera_to_world.r[i * 3 + a] * q[a];
    EXPECT_NEAR(r[i], p[i], 1e-6);
  }
}

TEST(CameraModel, ResizeRatioScalesIntrinsics) {
  const CameraModel c = CameraModel::make("v", kK, rotation_z(0, 0, 0, 1), 640, 480, 0.5);
  EXPECT_EQ(c.width, 320);
  EXPECT_EQ(c.height, 240);
  EXPECT_FLOAT_EQ(c.intrinsics.fx, 300);
  EXPECT_FLOAT_EQ(c.intrinsics.fy, 305);
  EXPECT_FLOAT_EQ(c.intrinsics.cx, 160);
  EXPECT_FLOAT_EQ(c.intrinsics.cy, 120);
}

TEST(CameraModel, SceneCameraRoundTripsThroughTheKernels) {
  // A scene pixel back-projected with camera_to_world projects to the same pixel with
  // world_to_camera.
  test::FieldScene scene;
  const CameraModel c = scene.camera(2);
  const std::vector<std::uint16_t> depth = scene.depth(2);
  kernels::BackprojectParams bp{c.width, c.height, c.intrinsics, c.camera_to_world,
                                kernels::Box3{{-9, -9, -9}, {9, 9, 9}}};
  const int n = c.width * c.height;
  std::vector<float> x(n), y(n), z(n), u(n), v(n), zc(n), d(n);
  std::vector<std::uint8_t> valid(n);
  kernels::backproject(bp, depth.data(), x.data(), y.data(), z.data(), valid.data());
  kernels::project_points(
      kernels::ViewProjection{c.width, c.height, c.intrinsics, c.world_to_camera}, depth.data(),
      kernels::PointsView{x.data(), y.data(), z.data(), n},
      kernels::ProjectedPoints{u.data(), v.data(), zc.data(), d.data()});
  int checked = 0;
  for (int i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    EXPECT_NEAR(u[i], i % c.width, 1e-3);
    EXPECT_NEAR(v[i], i / c.width, 1e-3);
    EXPECT_NEAR(zc[i], depth[i] / 1000.0f, 1e-5);
    ++checked;
  }
  EXPECT_GT(checked, n / 2);
}

TEST(CameraModel, RejectsBadMatricesNamingViewAndField) {
  const Matrix4Rows t = rotation_z(0.1, 0, 0, 1);
  EXPECT_EQ(error_of(kK, t), "");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    Matrix3Rows k;
    Matrix4Rows t;
    const char* needle;
  };
  Matrix3Rows k_nan = kK, k_fx0 = kK, k_fyneg = kK, k_skew = kK, k_row = kK, k_k22 = kK;
  k_nan[2] = nan;
  k_fx0[0] = 0;  // singular
  k_fyneg[4] = -610;
  k_skew[1] = 2;
  k_row[6] = 0.5;
  k_k22[8] = 0;  // singular
  Matrix4Rows t_nan = t, t_bottom = t, t_scaled = t, t_reflect = t, t_singular = t;
  t_nan[7] = std::numeric_limits<double>::infinity();
  t_bottom[14] = 0.2;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t_scaled[i * 4 + j] *= 1.01;
  for (int j = 0; j < 3; ++j) t_reflect[2 * 4 + j] = -t_reflect[2 * 4 + j];
  for (int j = 0; j < 3; ++j) t_singular[1 * 4 + j] = t_singular[0 * 4 + j];  // rank 2
  const Case cases[] = {
      {k_nan, t, "intrinsic[0][2] is not finite"},
      {k_fx0, t, "fx = K[0][0] = 0 must be > 0"},
      {k_fyneg, t, "fy = K[1][1] = -610 must be > 0"},
      {k_skew, t, "skew K[0][1] = 2"},
      {k_row, t, "K[2][0] = 0.5"},
      {k_k22, t, "K[2][2] = 0"},
      {kK, t_nan, "extrinsic[1][3] is not finite"},
      {kK, t_bottom, "bottom row must be 0 0 0 1"},
      {kK, t_scaled, "not orthonormal"},
      {kK, t_singular, "not orthonormal"},
      {kK, t_reflect, "determinant -1"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.k, c.t);
    EXPECT_NE(e.find("camera 'left_top_view': "), std::string::npos) << e;
    EXPECT_NE(e.find(c.needle), std::string::npos) << e << " / wanted: " << c.needle;
    EXPECT_EQ(camera_matrices_error("left_top_view", c.k, c.t), e);
  }
  EXPECT_NE(error_of(kK, t, 0.0).find("resize_ratio"), std::string::npos);
  EXPECT_NE(error_of(kK, t, nan).find("resize_ratio"), std::string::npos);
  EXPECT_NE(error_of(kK, t, 1e-4).find("empty image"), std::string::npos);
}

}  // namespace
}  // namespace gendp
