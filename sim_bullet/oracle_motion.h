#pragma once
// Shared pieces of the privileged-state oracles: a straight-line / slerp motion generator at
// bounded speed (what the oracles command at 10 Hz), the top-down TCP frame, and helpers.
#include <Eigen/Geometry>

#include "sim_bullet/arm_controller.h"

namespace gendp::sim {

// Moves a commanded TCP pose towards a goal: each step covers the same fraction of the
// translation and the rotation, bounded by speed * dt and angular_speed * dt.
class MotionGenerator {
 public:
  void reset(const Eigen::Isometry3d& pose, double gripper) {
    cmd_ = pose;
    gripper_ = gripper;
  }
  // Returns true once the command equals the goal.
  bool step_towards(const Eigen::Isometry3d& goal, double speed, double angular_speed, double dt);
  void set_gripper(double width) { gripper_ = width; }
  const Eigen::Isometry3d& command() const { return cmd_; }
  double gripper() const { return gripper_; }
  Action10 action() const { return make_action(cmd_.translation(), cmd_.linear(), gripper_); }

 private:
  Eigen::Isometry3d cmd_ = Eigen::Isometry3d::Identity();
  double gripper_ = 0.0;
};

// TCP rotation pointing straight down (z = -world z) with the finger closing axis (TCP y)
// along the horizontal direction `closing`.
Eigen::Matrix3d top_down_rotation(const Eigen::Vector3d& closing);
// Yaw of a top-down TCP rotation (angle of its x axis in the world xy-plane).
double tcp_yaw(const Eigen::Matrix3d& r);
double wrap_angle(double a);  // to (-pi, pi]
// The pose raised dz along world z (orientation kept).
inline Eigen::Isometry3d lifted(Eigen::Isometry3d t, double dz) {
  t.translation().z() += dz;
  return t;
}

// A takeover before the grasp (the oracles' take_over_grasping) descends straight onto the
// planned grasp from a TCP this close above it (horizontally within kDescendRadiusM, at most
// kDescendHeightM higher); from anywhere else it goes through the pre-grasp pose.
inline constexpr double kDescendRadiusM = 0.015;
inline constexpr double kDescendHeightM = 0.10;
bool above_grasp(const Eigen::Isometry3d& tcp, const Eigen::Isometry3d& grasp);
// The first command of an oracle taking over (take_over_holding / take_over_grasping), the
// motion reset to the TCP now. Holding: fingers closing; true, with `goal` the TCP lifted
// lift_m, when the hand is to rise first (lift_m > 0). Grasping: the fingers where they are;
// true, with the fingers opened to open_width, when it descends straight onto `grasp`.
bool start_holding_takeover(MotionGenerator& m, const Eigen::Isometry3d& tcp, double lift_m,
                            Eigen::Isometry3d& goal);
bool start_grasping_takeover(MotionGenerator& m, const Eigen::Isometry3d& tcp, double width,
                             const Eigen::Isometry3d& grasp, double open_width);

}  // namespace gendp::sim
