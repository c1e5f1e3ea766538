#pragma once
// The rotation of a decoded action as an arm command carries it: a unit quaternion (x, y, z, w)
// (ROS 2 poses, the DDS ActionChunk), and the rotation matrix the arm executes from it.
// `gendp deploy` sends this and the twin's in-process evaluation executes the same round trip,
// so over DDS and in process the arm is commanded the same pose to the last bit (the policy's
// float rotation is orthonormal only to ~1e-7; the quaternion makes it a rotation).
#include <Eigen/Geometry>
#include <array>

#include "core/action_decoding.h"

namespace gendp {

std::array<double, 4> command_quaternion_xyzw(const ArmAction& a);
Eigen::Matrix3d command_rotation(const std::array<double, 4>& quaternion_xyzw);

}  // namespace gendp
