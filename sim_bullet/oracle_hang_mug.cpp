#include "sim_bullet/oracle_hang_mug.h"

#include <algorithm>
#include <cmath>

namespace gendp::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 1.0 / kPolicyHz;
constexpr double kOpenWidth = 0.045;  // approach opening: fingers clear a 5 mm rim by ~2 cm
constexpr double kGraspBelowRim = 0.012;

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

// The point of the handle opening (mug frame, handle plane y = 0) with the most vertical
// clearance: scanning x between the body wall and the handle's centre line, the gap between
// the handle's lowest vertex above and highest vertex below. A small or half-round handle's
// clearance at the key frame's handle_centre can be less than the branch needs.
Eigen::Vector3d threading_point(const ObjectInstance& mug) {
  const MugKeyFrames& key = *mug.mug;
  const TriangleMesh& m = mug.mesh;
  std::vector<Eigen::Vector3d> handle;
  double wall = 0.0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    for (std::uint32_t vi : m.triangles[t]) {
      const auto& v = m.positions[vi];
      if (std::fabs(v[1]) > 0.003) continue;
      if (m.part[t] == kPartMugHandle) {
        handle.emplace_back(v[0], v[1], v[2]);
      } else if (m.part[t] == kPartMugBody || m.part[t] == kPartMugRim) {
        wall = std::max(wall, static_cast<double>(v[0]));  // widest wall (taper: the top)
      }
    }
  }
  Eigen::Vector3d best = vec(key.handle_centre);
  if (handle.empty() || wall <= 0.0) return best;
  double best_gap = -1.0;
  for (double x = wall + 0.008; x <= key.handle_centre[0] + 0.006; x += 0.001) {
    double upper = 1e9, lower = -1e9;
    for (const auto& h : handle) {
      if (std::fabs(h.x() - x) > 0.0015) continue;
      if (h.z() > key.handle_centre[2]) upper = std::min(upper, h.z());
      if (h.z() < key.handle_centre[2]) lower = std::max(lower, h.z());
    }
    if (upper > 1e8 || lower < -1e8) continue;
    if (upper - lower > best_gap) {
      best_gap = upper - lower;
      best = Eigen::Vector3d(x, 0.0, 0.5 * (upper + lower));
    }
  }
  return best;
}

}  // namespace

HangMugOracle::HangMugOracle(HangMugTask& task, int grasp_mode)
    : task_(task), mode_(((grasp_mode % kNumGraspModes) + kNumGraspModes) % kNumGraspModes) {
  const MugKeyFrames& key = *task_.mug().mug;
  const TreeKeyFrames& tree = *task_.tree().tree;
  const Eigen::Isometry3d mug0 = task_.mug_pose();
  const Eigen::Isometry3d tree_pose = task_.tree_pose();

  // Rim grasp point: opposite the handle (+x in the mug frame), or 35 degrees to a side.
  const double offsets[kNumGraspModes] = {0.0, 0.61, -0.61};
  const double phi = kPi + offsets[mode_];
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
  thread_point_ = threading_point(task_.mug());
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

Action10 HangMugOracle::next_action() {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  auto lifted = [&](const Eigen::Isometry3d& t, double dz) {
    Eigen::Isometry3d o = t;
    o.translation() += dz * up;
    return o;
  };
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
      if (task_.scene().in_contact(task_.mug_id(), task_.tree_id(), 5e-4) && phase_steps_ > 1) {
        enter(Phase::kOpen);
      } else if (motion_.step_towards(tcp_for_mug(lifted(hang_mug_, -0.05)), 0.015, 0.5, kDt)) {
        enter(Phase::kOpen);
      }
      break;
    case Phase::kOpen:
      motion_.set_gripper(kOpenWidth);
      if (phase_steps_ >= 5) {
        goal_ = lifted(motion_.command(), 0.10);
        enter(Phase::kRetreat);
      }
      break;
    case Phase::kRetreat:
      if (motion_.step_towards(goal_, 0.1, 1.0, kDt)) enter(Phase::kSettle);
      break;
    case Phase::kSettle:
      if (phase_steps_ >= 20) enter(Phase::kDone);
      break;
    case Phase::kDone:
      break;
  }
  return motion_.action();
}

}  // namespace gendp::sim
