#pragma once
// The low-level controller of the twin, the way the real cell's runs:
//   10 Hz policy targets (10-D: TCP xyz, 6-D rotation = first two columns of R, gripper
//   opening width in m; world frame)
//   -> 50 Hz: between the previous and the new target, position linearly and rotation by
//      slerp, k / 5 of the way at tick k = 1..5; IK (damped least squares, warm-started from
//      the previous tick's solution) per tick gives the joint target; the gripper width is
//      interpolated linearly too;
//   -> physics rate (>= 240 Hz, a multiple of 50): the robot's implicit joint PD holds that
//      joint target with the tick's joint velocity (difference of consecutive IK solutions
//      over 20 ms) as velocity feed-forward; RobotBody::update_grasp runs every physics step.
// The first target after reset() interpolates from the TCP pose the robot is at. With
// symmetric_gripper (default) a target is first replaced by its half-turn about the TCP z when
// that is nearer the previous target (the same grasp; no half-turn spin of the wrist).
//
// Errors: the constructor throws InitError for an unknown TCP link or a URDF the kinematic
// model rejects. apply() never throws: a non-finite action is ignored (the previous target is
// held) and counted in rejected_actions(); an IK tick that does not converge still commands its
// best (joint-limit clamped) solution from the previous tick's basin (no IK restarts) and is
// counted in ik_misses().
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "sim_bullet/robot_body.h"
#include "sim_bullet/scene.h"

namespace gendp {
class RobotModel;
class InverseKinematics;
}  // namespace gendp

namespace gendp::sim {

using Action10 = std::array<double, 10>;

struct ArmControllerConfig {
  std::string tcp_link = "panda_tcp";
  int policy_hz = 10;
  int control_hz = 50;
  // IK (core/inverse_kinematics.h): iterations and tolerances of a converged tick.
  int ik_max_iterations = 100;
  double ik_position_tolerance = 1e-4;  // m
  double ik_rotation_tolerance = 1e-3;  // rad
  // IK restarts (IkConfig::restarts) per tick. 0 (twin revision 4): a tracking controller stays
  // in the basin of the previous tick's solution. A restart converges in another basin, and the
  // tick commands that configuration 20 ms later: Insert Pencil eval seed 100003, the pencil in
  // the hole and the wrist at a limit, jumped a joint 5.4 rad in one tick and threw the arm.
  int ik_restarts = 0;
  // The gripper is symmetric under a half-turn about the TCP z (core/gripper_symmetry.h):
  // track whichever of a target and its half-turn is nearer the previous target.
  bool symmetric_gripper = true;
};

// TCP pose + gripper <-> 10-D action.
Action10 make_action(const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                     double gripper_width);
Eigen::Isometry3d action_pose(const Action10& action);  // rotation by Gram-Schmidt

class ArmController {
 public:
  ArmController(PhysicsScene& scene, RobotBody& robot, const std::string& urdf_path,
                const ArmControllerConfig& config = {});
  ~ArmController();
  ArmController(const ArmController&) = delete;
  ArmController& operator=(const ArmController&) = delete;

  // Restart the interpolation from the current measured state.
  void reset();
  // One policy period: 1 / policy_hz seconds of physics.
  void apply(const Action10& action);

  // TCP pose from the measured joint positions (kinematic model, world frame).
  Eigen::Isometry3d tcp_pose();
  // The TCP pose for arm joint positions q (RobotBody order).
  Eigen::Isometry3d tcp_pose_for(const std::vector<double>& q);
  // Arm joint positions reaching `target` (DLS IK, warm start `seed`); returns whether it
  // converged within the tolerances. `out` is always within the joint limits.
  bool solve_ik(const Eigen::Isometry3d& target, const std::vector<double>& seed,
                std::vector<double>& out);

  const Eigen::Isometry3d& last_target() const { return prev_pose_; }
  const std::vector<double>& last_joint_target() const { return q_cmd_; }
  int ik_misses() const { return ik_misses_; }
  int rejected_actions() const { return rejected_; }
  const ArmControllerConfig& config() const { return config_; }

 private:
  PhysicsScene& scene_;
  RobotBody& robot_;
  ArmControllerConfig config_;
  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<InverseKinematics> ik_;
  std::vector<double> full_seed_, full_out_;  // model positions (arm + fingers)
  Eigen::Isometry3d base_;
  int tcp_link_ = -1;
  std::vector<int> chain_;  // model position index of each arm joint (RobotBody order)
  int ticks_per_action_ = 5;
  int physics_per_tick_ = 5;

  Eigen::Isometry3d prev_pose_ = Eigen::Isometry3d::Identity();
  double prev_gripper_ = 0.0;
  std::vector<double> q_cmd_;
  int ik_misses_ = 0;
  int rejected_ = 0;
};

}  // namespace gendp::sim
