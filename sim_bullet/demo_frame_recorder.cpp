#include "sim_bullet/demo_frame_recorder.h"

#include "core/rotation_repr.h"
#include "sim_bullet/arm_controller.h"
#include "sim_bullet/task_hang_mug.h"  // to_isometry

namespace gendp::sim {

namespace {

void push_pose7(std::vector<double>& out, const Eigen::Isometry3d& t, double gripper) {
  const Eigen::Vector3d e = matrix_to_euler_xyz(t.linear());
  out.insert(out.end(), {t.translation().x(), t.translation().y(), t.translation().z(), e.x(),
                         e.y(), e.z(), gripper});
}

}  // namespace

void DemoFrameRecorder::begin(Task& task, Episode& e) {
  e.arms = 1;
  e.sim = true;
  e.joint_action_dim = 8;
  e.joint_pos_dim = 8;
  e.full_joint_pos_dim = 9;
  e.joint_vel_dim = 9;
  e.ee_vel_dim = 6;
  base_ = to_isometry(task.robot_base());
  prev_tcp_ = task.controller().tcp_pose();
  first_ = true;
}

void DemoFrameRecorder::observe(Task& task, Episode& e) {
  RobotBody& robot = task.robot();
  const auto q = robot.arm_positions();
  const auto qd = robot.arm_velocities();
  const auto fq = robot.finger_positions();
  const double width = robot.gripper_width();
  e.joint_pos.insert(e.joint_pos.end(), q.begin(), q.end());
  e.joint_pos.push_back(width);
  e.full_joint_pos.insert(e.full_joint_pos.end(), q.begin(), q.end());
  e.full_joint_pos.insert(e.full_joint_pos.end(), fq.begin(), fq.end());
  e.joint_vel.insert(e.joint_vel.end(), qd.begin(), qd.end());
  const auto fv = robot.finger_velocities();
  e.joint_vel.insert(e.joint_vel.end(), fv.begin(), fv.end());
  const Eigen::Isometry3d tcp = task.controller().tcp_pose();
  push_pose7(e.ee_pos, tcp, width);
  if (first_) {
    e.ee_vel.insert(e.ee_vel.end(), 6, 0.0);
  } else {
    const Eigen::Vector3d v = (tcp.translation() - prev_tcp_.translation()) * kPolicyHz;
    const Eigen::AngleAxisd aa(tcp.linear() * prev_tcp_.linear().transpose());
    const Eigen::Vector3d w = aa.axis() * aa.angle() * kPolicyHz;
    e.ee_vel.insert(e.ee_vel.end(), {v.x(), v.y(), v.z(), w.x(), w.y(), w.z()});
  }
  prev_tcp_ = tcp;
  first_ = false;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) e.robot_base_pose_in_world.push_back(base_.matrix()(i, j));
  }
}

void DemoFrameRecorder::act(Task& task, Episode& e, const Action10& a) {
  push_pose7(e.cartesian_action, action_pose(a), a[9]);
  const auto& qt = task.controller().last_joint_target();
  e.joint_action.insert(e.joint_action.end(), qt.begin(), qt.end());
  e.joint_action.push_back(a[9]);
  ++e.frames;
}

}  // namespace gendp::sim
