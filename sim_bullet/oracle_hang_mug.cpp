#include "sim_bullet/oracle_hang_mug.h"

#include <algorithm>
#include <cmath>

namespace gendp::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 1.0 / kPolicyHz;
constexpr double kOpenWidth = 0.045;  // approach opening: fingers clear a 5 mm rim by ~2 cm
constexpr double kGraspBelowRim = 0.012;
// Release: open wide (the fingers straddle the rim's wall), back out along the fingers and
// up, then let the mug settle. Before it, the held mug is turned over kTiltSteps policy steps
// by kTiltFraction of the angle to its hanging balance, so that it barely swings when let go
// (a mug released upright swings ~70 degrees and can jam or be thrown off the branch).
constexpr double kReleaseWidth = 0.06;
constexpr int kReleaseSteps = 3;
constexpr double kRetreatSpeed = 0.2;
constexpr double kRetreatLift = 0.10;
constexpr int kSettleSteps = 30;
constexpr int kTiltSteps = 10;
constexpr double kTiltFraction = 0.9;
constexpr double kCollisionMargin = 0.001;  // Bullet margin of every convex piece (scene.cpp)
// Rim grasp point per mode: opposite the handle (+x in the mug frame), or 35 degrees to a side.
constexpr double kGraspAngleOffset[HangMugOracle::kNumGraspModes] = {0.0, 0.61, -0.61};

Eigen::Vector3d vec(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

// Outer radius of the mug's top band along the horizontal direction d (object frame), from
// the physics pieces' points near the rim and near that direction.
double rim_outer_radius(const ObjectInstance& mug, const Eigen::Vector3d& d) {
  const double top = mug.mug->height;
  double best = 0.0;
  for (const auto& piece : mug.physics.pieces) {
    for (const auto& p : piece.points) {
      const Eigen::Vector3d v(p[0], p[1], 0.0);
      if (p[2] < top - 0.015) continue;
      const double along = v.dot(d);
      const double across = (v - along * d).norm();
      if (across < 0.012) best = std::max(best, along);
    }
  }
  return best > 0.0 ? best : mug.mug->body_radius;
}

// The point of the handle opening (mug frame, handle plane y = 0) put on the branch's centre
// line: the centre of the tallest clear gap in the mug's collision pieces (what the physics
// collides with) over a strip as wide as the branch plus both shapes' collision margins. The
// render mesh's loop can be larger than the pieces', so its centre can sit mm off theirs.
Eigen::Vector3d threading_point(const ObjectInstance& mug, const ObjectInstance& tree) {
  const MugKeyFrames& key = *mug.mug;
  const double half_width = tree.tree->branch_radius + 2 * kCollisionMargin;
  const HandleGap gap = handle_gap(mug.physics, key.handle_centre[2], half_width);
  if (!gap.found) return vec(key.handle_centre);
  return {gap.x, 0.0, gap.z};
}

}  // namespace

HangMugOracle::HangMugOracle(HangMugTask& task, int grasp_mode)
    : task_(task), mode_(((grasp_mode % kNumGraspModes) + kNumGraspModes) % kNumGraspModes) {
  const MugKeyFrames& key = *task_.mug().mug;
  const TreeKeyFrames& tree = *task_.tree().tree;
  const Eigen::Isometry3d mug0 = task_.mug_pose();
  const Eigen::Isometry3d tree_pose = task_.tree_pose();

  const double phi = kPi + kGraspAngleOffset[mode_];
  const Eigen::Vector3d d_m(std::cos(phi), std::sin(phi), 0.0);
  const double r_out = rim_outer_radius(task_.mug(), d_m);
  const Eigen::Vector3d g_m =
      (r_out - 0.0035) * d_m + Eigen::Vector3d(0, 0, key.height - kGraspBelowRim);
  const Eigen::Vector3d g_w = mug0 * g_m;
  const Eigen::Vector3d d_w = mug0.linear() * d_m;

  // Where the mug hangs: handle plane across the branch (handle axis = branch direction
  // projected on the table), the handle opening's centre on the branch's centre line.
  branch_dir_ = (tree_pose.linear() * vec(tree.branch_direction)).normalized();
  const Eigen::Vector3d root = tree_pose * vec(tree.branch_root);
  const Eigen::Vector3d tip = tree_pose * vec(tree.branch_tip);
  const double length = (tip - root).norm();
  Eigen::Vector3d b_h(branch_dir_.x(), branch_dir_.y(), 0.0);
  b_h.normalize();
  Eigen::Matrix3d r_hang;
  r_hang.col(1) = b_h;
  r_hang.col(2) = Eigen::Vector3d::UnitZ();
  r_hang.col(0) = b_h.cross(Eigen::Vector3d::UnitZ());
  const double along[kNumGraspModes] = {0.45, 0.35, 0.55};
  const Eigen::Vector3d hang_point = root + along[mode_] * length * branch_dir_;
  hang_mug_.linear() = r_hang;
  thread_point_ = threading_point(task_.mug(), task_.tree());
  hang_mug_.translation() = hang_point - r_hang * thread_point_;

  // Of the two top-down grasps (the gripper is symmetric) take the one that keeps the wrist
  // closest to its home yaw at both ends of the mug's turn.
  const double home_yaw = tcp_yaw(task_.controller().tcp_pose().linear());
  double best_cost = 1e9;
  for (double sign : {1.0, -1.0}) {
    Eigen::Isometry3d g = Eigen::Isometry3d::Identity();
    g.linear() = top_down_rotation(sign * d_w);
    g.translation() = g_w;
    const Eigen::Matrix3d r_at_hang = r_hang * mug0.linear().transpose() * g.linear();
    const double cost = std::max(std::fabs(wrap_angle(tcp_yaw(g.linear()) - home_yaw)),
                                 std::fabs(wrap_angle(tcp_yaw(r_at_hang) - home_yaw)));
    if (cost < best_cost) {
      best_cost = cost;
      grasp_tcp_ = g;
    }
  }
  mug_in_tcp_ = grasp_tcp_.inverse() * mug0;  // replaced by the measured one after the grasp
  motion_.reset(task_.controller().tcp_pose(), task_.robot().gripper_width());
  enter(Phase::kPreGrasp);
}

int HangMugOracle::grasp_mode_in_hand(HangMugTask& task) {
  const Eigen::Vector3d p = task.mug_pose().inverse() * task.controller().tcp_pose().translation();
  const double offset = wrap_angle(std::atan2(p.y(), p.x()) - kPi);
  int best = 0;
  for (int m = 1; m < kNumGraspModes; ++m) {
    if (std::fabs(wrap_angle(offset - kGraspAngleOffset[m])) <
        std::fabs(wrap_angle(offset - kGraspAngleOffset[best])))
      best = m;
  }
  return best;
}

void HangMugOracle::take_over_holding(double lift_m) {
  const Eigen::Isometry3d tcp = task_.controller().tcp_pose();
  mug_in_tcp_ = tcp.inverse() * task_.mug_pose();
  enter(start_holding_takeover(motion_, tcp, lift_m, goal_) ? Phase::kLift : Phase::kAbovePreHang);
}

void HangMugOracle::take_over_grasping() {
  const Eigen::Isometry3d tcp = task_.controller().tcp_pose();
  enter(start_grasping_takeover(motion_, tcp, task_.robot().gripper_width(), grasp_tcp_, kOpenWidth)
            ? Phase::kDescend
            : Phase::kPreGrasp);
}

void HangMugOracle::start_tilt() {
  tilt_start_ = motion_.command() * mug_in_tcp_;
  const Eigen::Isometry3d mug = task_.mug_pose();
  const TreeKeyFrames& tree = *task_.tree().tree;
  const Eigen::Vector3d root = task_.tree_pose() * vec(tree.branch_root);
  const Eigen::Vector3d th = mug * thread_point_;
  tilt_pivot_ = root + (th - root).dot(branch_dir_) * branch_dir_;
  // Signed angle about the branch from the pivot-to-centre-of-mass direction to straight down,
  // both projected across the branch.
  const Eigen::Vector3d com = mug * vec(task_.mug().physics.centre_of_mass);
  auto across = [&](const Eigen::Vector3d& v) { return v - v.dot(branch_dir_) * branch_dir_; };
  const Eigen::Vector3d a = across(com - tilt_pivot_).normalized();
  const Eigen::Vector3d b = across(-Eigen::Vector3d::UnitZ()).normalized();
  tilt_angle_ = kTiltFraction * std::atan2(a.cross(b).dot(branch_dir_), a.dot(b));
}

void HangMugOracle::enter(Phase p) {
  phase_ = p;
  phase_steps_ = 0;
}

Eigen::Isometry3d HangMugOracle::tcp_for_mug(const Eigen::Isometry3d& mug) const {
  return mug * mug_in_tcp_.inverse();
}

const char* HangMugOracle::phase_name() const {
  switch (phase_) {
    case Phase::kPreGrasp:
      return "pre_grasp";
    case Phase::kDescend:
      return "descend";
    case Phase::kClose:
      return "close";
    case Phase::kLift:
      return "lift";
    case Phase::kAbovePreHang:
      return "above_pre_hang";
    case Phase::kPreHang:
      return "pre_hang";
    case Phase::kThread:
      return "thread";
    case Phase::kLower:
      return "lower";
    case Phase::kTilt:
      return "tilt";
    case Phase::kOpen:
      return "open";
    case Phase::kRetreat:
      return "retreat";
    case Phase::kSettle:
      return "settle";
    case Phase::kDone:
      return "done";
  }
  return "unknown";
}

double HangMugOracle::noise_scale() const {
  switch (phase_) {
    case Phase::kPreGrasp:
    case Phase::kLift:
    case Phase::kAbovePreHang:
    case Phase::kPreHang:
      return 1.0;
    case Phase::kThread:
    case Phase::kLower:
      return 0.5;
    default:
      return 0.0;
  }
}

Action10 HangMugOracle::next_action() {
  ++phase_steps_;
  switch (phase_) {
    case Phase::kPreGrasp:
      motion_.set_gripper(kOpenWidth);
      if (motion_.step_towards(lifted(grasp_tcp_, 0.10), 0.3, 1.5, kDt)) enter(Phase::kDescend);
      break;
    case Phase::kDescend:
      if (motion_.step_towards(grasp_tcp_, 0.08, 1.0, kDt) && phase_steps_ > 2) {
        enter(Phase::kClose);
      }
      break;
    case Phase::kClose:
      motion_.set_gripper(0.0);
      if (phase_steps_ >= 6 && (task_.robot().grasp_engaged() || phase_steps_ >= 12)) {
        mug_in_tcp_ = task_.controller().tcp_pose().inverse() * task_.mug_pose();
        goal_ = lifted(motion_.command(), 0.12);
        enter(Phase::kLift);
      }
      break;
    case Phase::kLift:
      if (motion_.step_towards(goal_, 0.12, 1.0, kDt)) {
        enter(Phase::kAbovePreHang);
      }
      break;
    case Phase::kAbovePreHang:
    case Phase::kPreHang: {
      // Handle opening 4 cm beyond the branch tip (then straight down onto that point when
      // coming from above).
      const TreeKeyFrames& tree = *task_.tree().tree;
      const Eigen::Vector3d tip = task_.tree_pose() * vec(tree.branch_tip);
      const Eigen::Vector3d hang_point = hang_mug_ * thread_point_;
      Eigen::Isometry3d pre = hang_mug_;
      pre.translation() += (tip - hang_point) + 0.04 * branch_dir_;
      if (phase_ == Phase::kAbovePreHang) {
        if (motion_.step_towards(tcp_for_mug(lifted(pre, 0.06)), 0.2, 1.0, kDt)) {
          enter(Phase::kPreHang);
        }
      } else if (motion_.step_towards(tcp_for_mug(pre), 0.08, 0.8, kDt)) {
        enter(Phase::kThread);
      }
      break;
    }
    case Phase::kThread:
      if (motion_.step_towards(tcp_for_mug(hang_mug_), 0.05, 0.5, kDt)) enter(Phase::kLower);
      break;
    case Phase::kLower:
      // Lower until the handle rests on the branch (privileged contact state), at most 5 cm.
      if ((task_.scene().in_contact(task_.mug_id(), task_.tree_id(), 5e-4) && phase_steps_ > 1) ||
          motion_.step_towards(tcp_for_mug(lifted(hang_mug_, -0.05)), 0.015, 0.5, kDt)) {
        start_tilt();
        enter(Phase::kTilt);
      }
      break;
    case Phase::kTilt: {
      // Turn the held mug about the branch's centre line towards the pose it hangs in (its
      // centre of mass below the branch), so that it barely swings when it is let go.
      const double f = std::min(1.0, static_cast<double>(phase_steps_) / kTiltSteps);
      const Eigen::Isometry3d turn = Eigen::Translation3d(tilt_pivot_) *
                                     Eigen::AngleAxisd(f * tilt_angle_, branch_dir_) *
                                     Eigen::Translation3d(-tilt_pivot_);
      motion_.step_towards(tcp_for_mug(turn * tilt_start_), 0.3, 3.0, kDt);
      if (phase_steps_ >= kTiltSteps + 2) enter(Phase::kOpen);
      break;
    }
    case Phase::kOpen:
      motion_.set_gripper(kReleaseWidth);
      if (phase_steps_ >= kReleaseSteps) {
        // Back out along the fingers (off the rim), then up.
        goal_ = motion_.command();
        goal_.translation() -= kRetreatLift * goal_.linear().col(2);
        goal_ = lifted(goal_, 0.5 * kRetreatLift);
        enter(Phase::kRetreat);
      }
      break;
    case Phase::kRetreat:
      if (motion_.step_towards(goal_, kRetreatSpeed, 1.0, kDt)) enter(Phase::kSettle);
      break;
    case Phase::kSettle:
      if (phase_steps_ >= kSettleSteps) enter(Phase::kDone);
      break;
    case Phase::kDone:
      break;
  }
  return motion_.action();
}

}  // namespace gendp::sim
