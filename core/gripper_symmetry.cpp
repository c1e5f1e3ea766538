#include "core/gripper_symmetry.h"

namespace gendp {

Eigen::Matrix3d nearest_gripper_equivalent(const Eigen::Matrix3d& target,
                                           const Eigen::Matrix3d& from) {
  // The geodesic angle is monotone in -trace(from^T R): compare traces. With R' = R diag(-1,-1,1)
  // trace(from^T R') = -c0 - c1 + c2 for the column dots c_j = from_j . R_j.
  const double c0 = from.col(0).dot(target.col(0));
  const double c1 = from.col(1).dot(target.col(1));
  const double c2 = from.col(2).dot(target.col(2));
  if (-c0 - c1 + c2 > c0 + c1 + c2) {
    Eigen::Matrix3d flipped = target;
    flipped.col(0) = -target.col(0);
    flipped.col(1) = -target.col(1);
    return flipped;
  }
  return target;
}

}  // namespace gendp
