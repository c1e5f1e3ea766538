#include "platform/dds/action_chunk.h"

#include <Eigen/Geometry>
#include <cmath>

#include "core/arm_pose_command.h"

namespace gendp::dds {

int ActionChunk::step_at(double t) const {
  if (!(step_period > 0.0) || horizon <= 0) return -1;
  const double k = std::floor((t - execution_start) / step_period + 1e-6);
  if (!(k >= 0.0) || k >= horizon) return -1;
  return static_cast<int>(k);
}

ArmTarget to_arm_target(const ArmAction& a) {
  ArmTarget t;
  t.position = {a.xyz[0], a.xyz[1], a.xyz[2]};
  t.orientation_xyzw = command_quaternion_xyzw(a);
  t.gripper = a.gripper;
  return t;
}

std::array<double, 10> to_action10(const ArmTarget& t) {
  const Eigen::Matrix3d r = command_rotation(t.orientation_xyzw);
  return {t.position[0], t.position[1], t.position[2], r(0, 0), r(1, 0),
          r(2, 0),       r(0, 1),       r(1, 1),       r(2, 1), t.gripper};
}

ActionChunk decode_action_chunk(const ActionChunkMsg& m) {
  ActionChunk c;
  c.stamp = to_seconds(m.header.stamp);
  c.sequence_id = m.sequence_id;
  c.arms = static_cast<int>(m.arms);
  c.horizon = static_cast<int>(m.horizon);
  c.execution_start = to_seconds(m.execution_start);
  c.step_period = 1e-9 * m.step_period_ns;
  c.steps.resize(m.steps._length);
  for (std::uint32_t i = 0; i < m.steps._length; ++i) {
    const ArmStepMsg& s = m.steps._buffer[i];
    c.steps[i].position = {s.pose.position.x, s.pose.position.y, s.pose.position.z};
    c.steps[i].orientation_xyzw = {s.pose.orientation.x, s.pose.orientation.y, s.pose.orientation.z,
                                   s.pose.orientation.w};
    c.steps[i].gripper = s.gripper;
  }
  return c;
}

void ActionChunkMessage::set(const ActionChunk& c) {
  steps_.resize(c.steps.size());
  for (std::size_t i = 0; i < c.steps.size(); ++i) {
    ArmStepMsg& s = steps_[i];
    s.pose.position = {c.steps[i].position[0], c.steps[i].position[1], c.steps[i].position[2]};
    s.pose.orientation = {c.steps[i].orientation_xyzw[0], c.steps[i].orientation_xyzw[1],
                          c.steps[i].orientation_xyzw[2], c.steps[i].orientation_xyzw[3]};
    s.gripper = c.steps[i].gripper;
  }
  msg_.header.stamp = to_time_msg(c.stamp);
  msg_.header.frame_id = frame_id_;
  msg_.sequence_id = c.sequence_id;
  msg_.arms = static_cast<std::uint32_t>(c.arms);
  msg_.horizon = static_cast<std::uint32_t>(c.horizon);
  msg_.execution_start = to_time_msg(c.execution_start);
  msg_.step_period_ns = static_cast<std::uint32_t>(std::llround(c.step_period * 1e9));
  msg_.steps._maximum = static_cast<std::uint32_t>(steps_.size());
  msg_.steps._length = static_cast<std::uint32_t>(steps_.size());
  msg_.steps._buffer = steps_.data();
  msg_.steps._release = false;
}

}  // namespace gendp::dds
