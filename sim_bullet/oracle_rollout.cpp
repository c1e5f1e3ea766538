#include "sim_bullet/oracle_rollout.h"

#include "sim_bullet/object_catalog.h"

#include <cmath>

#include "core/init_error.h"
#include "core/mesh_file.h"
#include "core/robot_model.h"
#include "core/rotation_repr.h"
#include "sim_bullet/oracle_hang_mug.h"
#include "sim_bullet/oracle_insert_pencil.h"
#include "sim_bullet/render_jitter.h"
#include "sim_bullet/task_hang_mug.h"
#include "sim_bullet/task_insert_pencil.h"
#include "sim_bullet/view_recorder.h"

namespace gendp::sim {

namespace {

// Oracle of either task behind one interface.
struct AnyOracle {
  std::unique_ptr<HangMugOracle> hang;
  std::unique_ptr<InsertPencilOracle> pencil;
  Action10 next() { return hang ? hang->next_action() : pencil->next_action(); }
  bool finished() const { return hang ? hang->finished() : pencil->finished(); }
  double noise_scale() const { return hang ? hang->noise_scale() : pencil->noise_scale(); }
  const char* phase_name() const { return hang ? hang->phase_name() : pencil->phase_name(); }
};

void push_pose7(std::vector<double>& out, const Eigen::Isometry3d& t, double gripper) {
  const Eigen::Vector3d e = matrix_to_euler_xyz(t.linear());
  out.insert(out.end(), {t.translation().x(), t.translation().y(), t.translation().z(), e.x(),
                         e.y(), e.z(), gripper});
}

}  // namespace

OracleRollout::OracleRollout(const std::string& task_name, const TaskConfig& config,
                             const RolloutOptions& options)
    : name_(task_name),
      options_(options),
      task_(make_task(task_name, config)),
      cameras_(config.robot_urdf.empty() ? default_robot_urdf() : config.robot_urdf,
               options.cameras, options.raster) {}

OracleRollout::~OracleRollout() = default;

RolloutResult OracleRollout::run(std::uint64_t seed) {
  Task& task = *task_;
  task.reset(seed);
  RolloutResult result;
  result.instance = task.randomization().instance;
  AnyOracle oracle;
  if (name_ == "hang_mug") {
    result.grasp_mode = static_cast<int>(seed % HangMugOracle::kNumGraspModes);
    oracle.hang =
        std::make_unique<HangMugOracle>(static_cast<HangMugTask&>(task), result.grasp_mode);
  } else {
    result.grasp_mode = static_cast<int>(seed % InsertPencilOracle::kNumGraspModes);
    oracle.pencil = std::make_unique<InsertPencilOracle>(static_cast<InsertPencilTask&>(task),
                                                         result.grasp_mode);
  }

  Episode& e = result.episode;
  if (options_.record_images) {
    cameras_.begin_episode(task, seed);
    cameras_.begin_recording(e);
  }
  e.arms = 1;
  e.sim = true;
  e.joint_action_dim = 8;
  e.joint_pos_dim = 8;
  e.full_joint_pos_dim = 9;
  e.joint_vel_dim = 9;
  e.ee_vel_dim = 6;

  const Eigen::Isometry3d base = to_isometry(task.robot_base());
  Eigen::Isometry3d prev_tcp = task.controller().tcp_pose();
  ActionNoise noise(options_.action_noise, seed);
  bool first = true;
  while (!task.done() && !oracle.finished()) {
    RobotBody& robot = task.robot();
    // Observation.
    if (options_.record_images) cameras_.record(task, e);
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
    if (first) {
      e.ee_vel.insert(e.ee_vel.end(), 6, 0.0);
    } else {
      const Eigen::Vector3d v = (tcp.translation() - prev_tcp.translation()) * kPolicyHz;
      const Eigen::AngleAxisd aa(tcp.linear() * prev_tcp.linear().transpose());
      const Eigen::Vector3d w = aa.axis() * aa.angle() * kPolicyHz;
      e.ee_vel.insert(e.ee_vel.end(), {v.x(), v.y(), v.z(), w.x(), w.y(), w.z()});
    }
    prev_tcp = tcp;
    first = false;
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) e.robot_base_pose_in_world.push_back(base.matrix()(i, j));
    }
    // Action.
    const Action10 a = oracle.next();
    push_pose7(e.cartesian_action, action_pose(a), a[9]);
    result.phases.push_back(oracle.phase_name());
    if (options_.action_noise.enabled()) {
      task.step(noise.perturb(a, oracle.noise_scale()));
      result.noise_offset_m.push_back(noise.last_offset().norm());
    } else {
      task.step(a);
      result.noise_offset_m.push_back(0.0);
    }
    const auto& qt = task.controller().last_joint_target();
    e.joint_action.insert(e.joint_action.end(), qt.begin(), qt.end());
    e.joint_action.push_back(a[9]);
    ++e.frames;
  }
  result.steps = task.steps_taken();
  double noise_sq = 0.0;
  for (double d : result.noise_offset_m) noise_sq += d * d;
  if (e.frames > 0) result.noise_rms_m = std::sqrt(noise_sq / e.frames);
  result.success = task.success();
  if (options_.record_images && cameras_.recorded_frames() != e.frames) {
    throw InitError("sim::OracleRollout: recorded frames differ from steps");
  }
  return result;
}

}  // namespace gendp::sim
