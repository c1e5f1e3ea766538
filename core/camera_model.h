#pragma once
// One calibrated view as recorded (spec §1.1, §1.3): a 3×3 pinhole intrinsic matrix and a
// 4×4 world-in-camera extrinsic (T_cam<-world), both row-major, turned into the kernels'
// float parameters: Intrinsics, world->camera Pose (projection) and camera->world Pose
// (back-projection, the inverse computed in double).
//
// make() validates and throws InitError naming the view and the field at fault:
//   - every entry finite;
//   - intrinsics: fx = K[0][0] > 0, fy = K[1][1] > 0 (so K is invertible), K[1][0], K[2][0],
//     K[2][1] = 0 and K[2][2] = 1 (a pinhole with no skew: K[0][1] = 0, the kernels have no
//     skew term), all within kCameraMatrixTolerance relative to fx;
//   - extrinsics: bottom row 0 0 0 1 and a proper rotation, |R^T R - I| <= kRotationTolerance
//     entrywise and det R > 0 (a reflection or scaled matrix is rejected: not invertible as a
//     rigid motion).
// resize_ratio scales fx, fy, cx, cy (K[2][2] stays 1), as the authors do when the 480×640
// recordings are resized to 240×320 by nearest neighbour (spec §1.1).
#include <array>
#include <string>

#include "kernels/geometry.h"

namespace gendp {

inline constexpr double kCameraMatrixTolerance = 1e-6;
inline constexpr double kRotationTolerance = 1e-4;

using Matrix3Rows = std::array<double, 9>;   // row-major 3×3
using Matrix4Rows = std::array<double, 16>;  // row-major 4×4

struct CameraModel {
  kernels::Intrinsics intrinsics;
  kernels::Pose world_to_camera;  // the recorded extrinsic
  kernels::Pose camera_to_world;  // its inverse
  int width = 0, height = 0;      // image size after the resize

  // Throws InitError("camera '<view>': <field>: ...") on invalid input. width and height are
  // the recorded image size (before resize_ratio); they must be positive, and with the ratio
  // give the resized size round(width * ratio).
  static CameraModel make(const std::string& view, const Matrix3Rows& intrinsic,
                          const Matrix4Rows& world_in_camera, int width, int height,
                          double resize_ratio = 1.0);
};

// The check make() runs, as a message ("" when valid); for callers that validate
// per-frame matrices without exceptions (the message is the same InitError text).
std::string camera_matrices_error(const std::string& view, const Matrix3Rows& intrinsic,
                                  const Matrix4Rows& world_in_camera);

}  // namespace gendp
