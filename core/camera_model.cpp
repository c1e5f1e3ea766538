#include "core/camera_model.h"

#include <cmath>
#include <sstream>

#include "core/init_error.h"

namespace gendp {
namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

std::string check_intrinsic(const std::string& p, const Matrix3Rows& k) {
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(k[i])) {
      return p + "intrinsic[" + std::to_string(i / 3) + "][" + std::to_string(i % 3) +
             "] is not finite";
    }
  }
  if (!(k[0] > 0.0)) return p + "intrinsic fx = K[0][0] = " + fmt(k[0]) + " must be > 0";
  if (!(k[4] > 0.0)) return p + "intrinsic fy = K[1][1] = " + fmt(k[4]) + " must be > 0";
  const double tol = kCameraMatrixTolerance * k[0];
  const struct {
    int index;
    double want;
    const char* what;
  } fixed[] = {{1, 0.0, "skew K[0][1]"},
               {3, 0.0, "K[1][0]"},
               {6, 0.0, "K[2][0]"},
               {7, 0.0, "K[2][1]"},
               {8, 1.0, "K[2][2]"}};
  for (const auto& f : fixed) {
    const double scale = f.index == 8 ? kCameraMatrixTolerance : tol;
    if (std::fabs(k[f.index] - f.want) > scale) {
      return p + "intrinsic " + f.what + " = " + fmt(k[f.index]) + ", expected " + fmt(f.want) +
             " (a pinhole matrix without skew)";
    }
  }
  return "";
}

std::string check_extrinsic(const std::string& p, const Matrix4Rows& t) {
  for (int i = 0; i < 16; ++i) {
    if (!std::isfinite(t[i])) {
      return p + "extrinsic[" + std::to_string(i / 4) + "][" + std::to_string(i % 4) +
             "] is not finite";
    }
  }
  const double bottom[4] = {0, 0, 0, 1};
  for (int j = 0; j < 4; ++j) {
    if (std::fabs(t[12 + j] - bottom[j]) > kCameraMatrixTolerance) {
      return p + "extrinsic bottom row must be 0 0 0 1, has " + fmt(t[12]) + " " + fmt(t[13]) +
             " " + fmt(t[14]) + " " + fmt(t[15]);
    }
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double dot = 0;
      for (int a = 0; a < 3; ++a) dot += t[a * 4 + i] * t[a * 4 + j];
      if (std::fabs(dot - (i == j ? 1.0 : 0.0)) > kRotationTolerance) {
        return p + "extrinsic rotation is not orthonormal (R^T R [" + std::to_string(i) + "][" +
               std::to_string(j) + "] = " + fmt(dot) + "); not an invertible rigid motion";
      }
    }
  }
  const double det = t[0] * (t[5] * t[10] - t[6] * t[9]) - t[1] * (t[4] * t[10] - t[6] * t[8]) +
                     t[2] * (t[4] * t[9] - t[5] * t[8]);
  if (!(det > 0.0)) {
    return p + "extrinsic rotation has determinant " + fmt(det) + " (a reflection)";
  }
  return "";
}

}  // namespace

std::string camera_matrices_error(const std::string& view, const Matrix3Rows& intrinsic,
                                  const Matrix4Rows& world_in_camera) {
  const std::string p = "camera '" + view + "': ";
  std::string e = check_intrinsic(p, intrinsic);
  if (e.empty()) e = check_extrinsic(p, world_in_camera);
  return e;
}

CameraModel CameraModel::make(const std::string& view, const Matrix3Rows& k, const Matrix4Rows& t,
                              int width, int height, double resize_ratio) {
  const std::string p = "camera '" + view + "': ";
  if (const std::string e = camera_matrices_error(view, k, t); !e.empty()) throw InitError(e);
  if (!(resize_ratio > 0.0) || !std::isfinite(resize_ratio)) {
    throw InitError(p + "resize_ratio = " + fmt(resize_ratio) + " must be finite and > 0");
  }
  if (width <= 0 || height <= 0) {
    throw InitError(p + "image size " + std::to_string(width) + "x" + std::to_string(height) +
                    " must be positive");
  }
  CameraModel c;
  c.width = static_cast<int>(std::lround(width * resize_ratio));
  c.height = static_cast<int>(std::lround(height * resize_ratio));
  if (c.width <= 0 || c.height <= 0) {
    throw InitError(p + "resize_ratio " + fmt(resize_ratio) + " leaves an empty image");
  }
  c.intrinsics.fx = static_cast<float>(k[0] * resize_ratio);
  c.intrinsics.fy = static_cast<float>(k[4] * resize_ratio);
  c.intrinsics.cx = static_cast<float>(k[2] * resize_ratio);
  c.intrinsics.cy = static_cast<float>(k[5] * resize_ratio);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      c.world_to_camera.r[i * 3 + j] = static_cast<float>(t[i * 4 + j]);
      c.camera_to_world.r[i * 3 + j] = static_cast<float>(t[j * 4 + i]);  // R^T
    }
    c.world_to_camera.t[i] = static_cast<float>(t[i * 4 + 3]);
    // -R^T t, in double.
    double ti = 0;
    for (int a = 0; a < 3; ++a) ti -= t[a * 4 + i] * t[a * 4 + 3];
    c.camera_to_world.t[i] = static_cast<float>(ti);
  }
  return c;
}

}  // namespace gendp
