#pragma once
// The test Panda as a one-arm RobotSet with its base at `base` (world frame, no rotation).
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "core/robot_model.h"
#include "tests/support/robot_test_assets.h"

namespace gendp::test {

inline RobotSet panda_robot_set(const Eigen::Vector3d& base) {
  auto panda = std::make_shared<const RobotModel>(RobotModel::from_urdf_file(panda_urdf_path()));
  ArmPlacement arm{"arm", panda, Eigen::Isometry3d::Identity()};
  arm.base.translation() = base;
  return RobotSet(std::vector<ArmPlacement>{arm});
}

}  // namespace gendp::test
