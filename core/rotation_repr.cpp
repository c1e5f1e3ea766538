#include "core/rotation_repr.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace gendp {
namespace {

bool finite(const Eigen::Vector3d& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

}  // namespace

Eigen::Matrix3d rot6d_to_matrix(const Rot6d& r6) {
  constexpr double kTiny = 1e-12;
  Eigen::Vector3d a1 = r6.head<3>();
  Eigen::Vector3d a2 = r6.tail<3>();
  if (!finite(a1) || a1.norm() < kTiny) a1 = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d b1 = a1.normalized();
  Eigen::Vector3d b2 = finite(a2) ? Eigen::Vector3d(a2 - b1.dot(a2) * b1) : Eigen::Vector3d::Zero();
  // Relative test: a2 (almost) parallel to a1 leaves no usable second direction.
  if (b2.norm() < 1e-9 * std::max(1.0, finite(a2) ? a2.norm() : 0.0)) {
    const Eigen::Vector3d e =
        std::abs(b1.y()) < 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
    b2 = e - b1.dot(e) * b1;
  }
  b2.normalize();
  Eigen::Matrix3d r;
  r.col(0) = b1;
  r.col(1) = b2;
  r.col(2) = b1.cross(b2);
  return r;
}

Rot6d matrix_to_rot6d(const Eigen::Matrix3d& r) {
  Rot6d r6;
  r6.head<3>() = r.col(0);
  r6.tail<3>() = r.col(1);
  return r6;
}

Eigen::Matrix3d euler_xyz_to_matrix(const Eigen::Vector3d& e) {
  return (Eigen::AngleAxisd(e.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(e.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(e.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d matrix_to_euler_xyz(const Eigen::Matrix3d& r) {
  // atan2 rather than asin: well conditioned near pitch = +-pi/2.
  const double c = std::hypot(r(0, 0), r(1, 0));
  const double pitch = std::atan2(-r(2, 0), c);
  if (c < 1e-9) {
    // Gimbal lock: R = Rz(yaw) Ry(+-pi/2) Rx(roll) depends on roll -+ yaw only.
    return {std::atan2(-r(1, 2), r(1, 1)), pitch, 0.0};
  }
  return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
}

Rot6d euler_xyz_to_rot6d(const Eigen::Vector3d& e) {
  return matrix_to_rot6d(euler_xyz_to_matrix(e));
}

Eigen::Vector3d rot6d_to_euler_xyz(const Rot6d& r6) {
  return matrix_to_euler_xyz(rot6d_to_matrix(r6));
}

}  // namespace gendp
