#include "platform/dds/twin/twin_arm.h"

namespace gendp::dds {

ArmState TwinArm::state() {
  sim::RobotBody& robot = task_.robot();
  ArmState s;
  // The arm's joints then every finger joint, as a Franka driver's joint_states lists them
  // ("panda_joint1".."panda_joint7", "panda_finger_joint1", "panda_finger_joint2").
  s.joint_names = robot.arm_joint_names();
  const std::string& first = s.joint_names.front();
  const std::string prefix = first.substr(0, first.rfind('_') + 1);
  for (int f = 0; f < robot.num_finger_joints(); ++f)
    s.joint_names.push_back(prefix + "finger_joint" + std::to_string(f + 1));
  s.position = robot.arm_positions();
  const auto fq = robot.finger_positions();
  s.position.insert(s.position.end(), fq.begin(), fq.end());
  s.velocity = robot.arm_velocities();
  const auto fv = robot.finger_velocities();
  s.velocity.insert(s.velocity.end(), fv.begin(), fv.end());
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
