#pragma once
// A parallel-jaw gripper is symmetric under a half-turn about its approach axis (TCP z): the
// target R and R * Rz(pi) close the same two fingers on the same object, with the fingers
// swapped. A policy whose observation is the gripper's points cannot tell them apart, and it
// can sample either (Hang Mug, cpu preset: 30 % of replayed rows came out half a turn from the
// demonstrated rotation). Tracking each target literally would spin the wrist by pi between
// rows and throw a held object; the controller tracks whichever of the two is nearer the
// rotation it is coming from. Continuous targets (an oracle's, a teleoperator's: rows less than
// 90 degrees apart) are returned unchanged.
#include <Eigen/Core>

namespace gendp {

// target or target * diag(-1, -1, 1), whichever is nearer `from` (geodesic angle); ties keep
// target.
Eigen::Matrix3d nearest_gripper_equivalent(const Eigen::Matrix3d& target,
                                           const Eigen::Matrix3d& from);

}  // namespace gendp
