#include "sim_bullet/arm_controller.h"

#include <algorithm>
#include <cmath>

#include "core/gripper_symmetry.h"
#include "core/init_error.h"
#include "core/inverse_kinematics.h"
#include "core/robot_model.h"
#include "core/rotation_repr.h"

namespace gendp::sim {

namespace {

Eigen::Isometry3d to_iso(const BodyPose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const auto& q = p.orientation_xyzw;
  t.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position[0], p.position[1], p.position[2]);
  return t;
}

bool all_finite(const Action10& a) {
  for (double v : a) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

Action10 make_action(const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                     double gripper_width) {
  const Rot6d r6 = matrix_to_rot6d(rotation);
  return {position.x(), position.y(), position.z(), r6[0], r6[1],
          r6[2],        r6[3],        r6[4],        r6[5], gripper_width};
}

Eigen::Isometry3d action_pose(const Action10& a) {
  Rot6d r6;
  r6 << a[3], a[4], a[5], a[6], a[7], a[8];
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rot6d_to_matrix(r6);
  t.translation() = Eigen::Vector3d(a[0], a[1], a[2]);
  return t;
}

ArmController::ArmController(PhysicsScene& scene, RobotBody& robot, const std::string& urdf_path,
                             const ArmControllerConfig& config)
    : scene_(scene), robot_(robot), config_(config) {
  if (config_.policy_hz < 1 || config_.control_hz % config_.policy_hz != 0) {
    throw InitError("sim::ArmController: control_hz must be a multiple of policy_hz");
  }
  const double per_tick = scene_.world().config().step_hz / config_.control_hz;
  if (std::fabs(per_tick - std::round(per_tick)) > 1e-9 || per_tick < 1) {
    throw InitError("sim::ArmController: the physics rate must be a multiple of control_hz");
  }
  ticks_per_action_ = config_.control_hz / config_.policy_hz;
  physics_per_tick_ = static_cast<int>(std::lround(per_tick));
  model_ = std::make_shared<const RobotModel>(RobotModel::from_urdf_file(urdf_path));
  IkConfig ik;
  ik.max_iterations = config_.ik_max_iterations;
  ik.position_tolerance = config_.ik_position_tolerance;
  ik.rotation_tolerance = config_.ik_rotation_tolerance;
  ik.restarts = config_.ik_restarts;
  ik_ = std::make_unique<InverseKinematics>(*model_, config_.tcp_link, ik);
  for (const std::string& joint : robot_.arm_joint_names()) {
    const int p = model_->find_position(joint);
    if (p < 0) throw InitError("sim::ArmController: joint '" + joint + "' not in the model");
    chain_.push_back(p);
  }
  full_seed_.assign(static_cast<std::size_t>(model_->num_positions()), 0.0);
  full_out_ = full_seed_;
  // The robot body's base pose (world <- root link).
  base_ = to_iso(robot_.link_pose(-1));
  reset();
}

ArmController::~ArmController() = default;

Eigen::Isometry3d ArmController::tcp_pose_for(const std::vector<double>& q) {
  for (std::size_t j = 0; j < chain_.size() && j < q.size(); ++j) full_seed_[chain_[j]] = q[j];
  return ik_->tcp_pose(base_, full_seed_);
}

Eigen::Isometry3d ArmController::tcp_pose() {
  return tcp_pose_for(robot_.arm_positions());
}

bool ArmController::solve_ik(const Eigen::Isometry3d& target, const std::vector<double>& seed,
                             std::vector<double>& out) {
  for (std::size_t j = 0; j < chain_.size(); ++j) full_seed_[chain_[j]] = seed[j];
  const Eigen::Vector3d xyz = target.translation();
  const Eigen::Matrix3d rot = target.linear();
  const IkResult r = ik_->solve(base_, xyz, rot, full_seed_, full_out_);
  out.resize(chain_.size());
  for (std::size_t j = 0; j < chain_.size(); ++j) out[j] = full_out_[chain_[j]];
  return r.converged;
}

void ArmController::reset() {
  q_cmd_ = robot_.arm_positions();
  prev_pose_ = tcp_pose_for(q_cmd_);
  prev_gripper_ = robot_.gripper_target();
}

void ArmController::apply(const Action10& action) {
  Eigen::Isometry3d target = prev_pose_;
  double gripper = prev_gripper_;
  if (all_finite(action)) {
    target = action_pose(action);
    if (config_.symmetric_gripper)
      target.linear() = nearest_gripper_equivalent(target.linear(), prev_pose_.linear());
    gripper = action[9];
  } else {
    ++rejected_;
  }
  const Eigen::Quaterniond q0(prev_pose_.linear()), q1(target.linear());
  const double tick_dt = 1.0 / config_.control_hz;
  std::vector<double> q_new;
  std::vector<double> qd(q_cmd_.size());
  for (int k = 1; k <= ticks_per_action_; ++k) {
    const double a = static_cast<double>(k) / ticks_per_action_;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = (1.0 - a) * prev_pose_.translation() + a * target.translation();
    pose.linear() = q0.slerp(a, q1).toRotationMatrix();
    if (!solve_ik(pose, q_cmd_, q_new)) ++ik_misses_;
    for (std::size_t j = 0; j < qd.size(); ++j) qd[j] = (q_new[j] - q_cmd_[j]) / tick_dt;
    q_cmd_ = q_new;
    robot_.set_arm_targets(q_cmd_, qd);
    robot_.set_gripper_target((1.0 - a) * prev_gripper_ + a * gripper);
    for (int s = 0; s < physics_per_tick_; ++s) {
      scene_.step(1);
      robot_.update_grasp();
    }
  }
  prev_pose_ = target;
  prev_gripper_ = gripper;
}

}  // namespace gendp::sim
