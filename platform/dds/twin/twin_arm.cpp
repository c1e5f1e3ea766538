#include "platform/dds/twin/twin_arm.h"

namespace gendp::dds {

ArmState TwinArm::state() {
  sim::RobotBody& robot = task_.robot();
  ArmState s;
  s.joint_names = robot.arm_joint_names();
  s.joint_names.push_back("gripper_width");
  s.position = robot.arm_positions();
  s.position.push_back(robot.gripper_width());
  s.velocity = robot.arm_velocities();
  s.velocity.push_back(0.0);
  const Eigen::Isometry3d tcp = task_.controller().tcp_pose();
  const Eigen::Quaterniond q(tcp.linear());
  ArmTarget ee;
  ee.position = {tcp.translation().x(), tcp.translation().y(), tcp.translation().z()};
  ee.orientation_xyzw = {q.x(), q.y(), q.z(), q.w()};
  ee.gripper = robot.gripper_width();
  s.end_effectors.push_back(ee);
  return s;
}

void TwinArm::command(std::span<const ArmTarget> targets) {
  holding_ = false;
  task_.step(to_action10(targets.front()));
}

void TwinArm::hold() {
  if (!holding_) {
    const Eigen::Isometry3d tcp = task_.controller().tcp_pose();
    hold_target_ = sim::make_action(tcp.translation(), tcp.linear(), task_.robot().gripper_width());
    holding_ = true;
  }
  ++held_;
  task_.step(hold_target_);
}

}  // namespace gendp::dds
