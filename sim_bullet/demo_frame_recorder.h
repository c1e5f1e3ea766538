#pragma once
// The robot-state side of a recorded demonstration in the authors' episode layout (the keys
// oracle_rollout.h lists): per frame, the observation before the step and the commanded
// action after it. Shared by the oracle's demonstrations and the recovery demonstrations
// recorded after a policy hands the arm to the oracle (policy_rollout.h), so both files are
// the same layout from the same code.
//
//   DemoFrameRecorder rec;  rec.begin(task, episode);
//   each step: rec.observe(task, episode); a = ...; task.step(a); rec.act(task, episode, a);
#include <Eigen/Geometry>

#include "platform/episode_file.h"
#include "sim_bullet/task.h"

namespace gendp::sim {

class DemoFrameRecorder {
 public:
  // One arm, the twin's joint layout (7 arm joints + gripper).
  void begin(Task& task, Episode& episode);
  // joint_pos, full_joint_pos, joint_vel, ee_pos, ee_vel (finite difference to the previous
  // observe, zero on the first), robot_base_pose_in_world.
  void observe(Task& task, Episode& episode);
  // After task.step(command): cartesian_action = the command, joint_action = the controller's
  // IK joint target of the last 50 Hz tick + the commanded width; counts the frame.
  void act(Task& task, Episode& episode, const Action10& command);

 private:
  Eigen::Isometry3d base_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d prev_tcp_ = Eigen::Isometry3d::Identity();
  bool first_ = true;
};

}  // namespace gendp::sim
