#include "core/arm_pose_command.h"

namespace gendp {

std::array<double, 4> command_quaternion_xyzw(const ArmAction& a) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = a.rotation[3 * i + j];
  }
  const Eigen::Quaterniond n = Eigen::Quaterniond(r).normalized();
  return {n.x(), n.y(), n.z(), n.w()};
}

Eigen::Matrix3d command_rotation(const std::array<double, 4>& q) {
  return Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
}

}  // namespace gendp
