#pragma once
// Rotation representations used by actions, datasets and IK.
//
//  - 6-D rotation (Zhou et al., CVPR 2019): the first two COLUMNS of R, stacked
//    r6 = (R00, R10, R20, R01, R11, R21). Back to R by Gram-Schmidt:
//    b1 = a1 / |a1|, b2 = normalise(a2 - (b1 . a2) b1), b3 = b1 x b2, R = [b1 b2 b3].
//    (PyTorch3D's matrix_to_rotation_6d takes the first two ROWS instead, i.e. this function
//    applied to R^T; the spec fixes columns.)
//  - Euler angles about static (extrinsic) x, y, z axes, e = (roll, pitch, yaw):
//    R = Rz(yaw) Ry(pitch) Rx(roll) — scipy's from_euler("xyz"), URDF's rpy. The inverse
//    returns pitch in [-pi/2, pi/2], roll and yaw in (-pi, pi]; at gimbal lock
//    (|cos pitch| < 1e-9) yaw is set to 0 and the whole twist goes into roll.
//
// Policies output arbitrary 6-vectors, so rot6d_to_matrix never fails: a zero or non-finite
// first column is replaced by the x axis, a second column parallel to the first by the
// first of (y axis, z axis) that is not; the result is always a rotation matrix. The
// functions are pure and allocate nothing.
// First, before Eigen: silences GCC 12's false AVX-512 warnings (see kernels/simd.h).
#include "kernels/simd.h"

#include <Eigen/Core>

namespace gendp {

using Rot6d = Eigen::Matrix<double, 6, 1>;

Eigen::Matrix3d rot6d_to_matrix(const Rot6d& r6);
Rot6d matrix_to_rot6d(const Eigen::Matrix3d& r);

Eigen::Matrix3d euler_xyz_to_matrix(const Eigen::Vector3d& roll_pitch_yaw);
Eigen::Vector3d matrix_to_euler_xyz(const Eigen::Matrix3d& r);

// Convenience for the 10-D action block: Euler (static xyz) -> 6-D and back.
Rot6d euler_xyz_to_rot6d(const Eigen::Vector3d& roll_pitch_yaw);
Eigen::Vector3d rot6d_to_euler_xyz(const Rot6d& r6);

}  // namespace gendp
