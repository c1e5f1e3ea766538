#include "sim_bullet/oracle_insert_pencil.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

namespace gendp::sim {

namespace {

constexpr double kDt = 1.0 / kPolicyHz;
// Grasp point per mode: this fraction of the graspable half length from the body's centre
// towards the eraser.
constexpr double kTowardsEraser[InsertPencilOracle::kNumGraspModes] = {0.3, 0.5, 0.65};
// The path's heights and depths, shared by the motion (next_action) and its plan.
constexpr double kPreGraspAboveM = 0.10;    // the pre-grasp pose above the grasp
constexpr double kLiftM = 0.12;             // the lift after the grasp
constexpr double kAboveOpeningM = 0.05;     // the turn ends this far above the pre-insert pose
constexpr double kPreInsertDepthM = -0.04;  // the tip 4 cm outside the opening
double insert_depth(const SharpenerKeyFrames& hole) {
  return std::max(0.01, hole.hole_depth - 0.008);
}

Eigen::Vector3d vec(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

Eigen::Matrix3d yaw_rotation(double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace

InsertPencilOracle::InsertPencilOracle(InsertPencilTask& task, int grasp_mode)
    : task_(task), mode_(((grasp_mode % kNumGraspModes) + kNumGraspModes) % kNumGraspModes) {
  const PencilKeyFrames& key = *task_.pencil().pencil;
  const Eigen::Isometry3d pencil0 = task_.pencil_pose();
  const Eigen::Vector3d axis_m = vec(key.tip_axis);
  const Eigen::Vector3d g_m =
      vec(key.grasp_centre) - kTowardsEraser[mode_] * key.grasp_half_length * axis_m;
  Eigen::Vector3d g_w = pencil0 * g_m;
  g_w.z() += 0.008;  // fingertips 9 mm below the TCP: reach just past the pencil's axis
  const Eigen::Vector3d axis_w = pencil0.linear() * axis_m;
  const Eigen::Vector3d closing = Eigen::Vector3d::UnitZ().cross(axis_w);

  // Inserted: the pencil turned about the vertical so its tip axis points into the hole.
  const Eigen::Vector3d into_hole = -task_.hole_axis_world();
  const double turn = std::atan2(into_hole.y(), into_hole.x()) - std::atan2(axis_w.y(), axis_w.x());
  insert_rotation_ = yaw_rotation(turn) * pencil0.linear();

  // Two grasps (closing either way across the pencil), each turning the pencil into the hole
  // the short or the long way round. Revision 2 took the grasp with the smaller wrist turn from
  // home, the short way; that one still, unless it brings the wrist (joint 7) within
  // kWristMarginRad of a limit on the way, then the first of the others (other grasp short,
  // first grasp long, other long) that does not, else the one with the most room (oracle
  // revision 3).
  const double home_yaw = tcp_yaw(task_.controller().tcp_pose().linear());
  std::array<Eigen::Isometry3d, 2> grasps;
  std::array<double, 2> cost{};
  for (int k = 0; k < 2; ++k) {
    Eigen::Isometry3d& g = grasps[k];
    g = Eigen::Isometry3d::Identity();
    g.linear() = top_down_rotation((k == 0 ? 1.0 : -1.0) * closing);
    g.translation() = g_w;
    const Eigen::Matrix3d r_at_insert =
        insert_rotation_ * pencil0.linear().transpose() * g.linear();
    cost[k] = std::max(std::fabs(wrap_angle(tcp_yaw(g.linear()) - home_yaw)),
                       std::fabs(wrap_angle(tcp_yaw(r_at_insert) - home_yaw)));
  }
  const int first = cost[1] < cost[0] ? 1 : 0;
  double best_room = -2.0;
  for (const auto& [k, long_way] : {std::pair{first, false}, std::pair{1 - first, false},
                                    std::pair{first, true}, std::pair{1 - first, true}}) {
    pencil_in_tcp_ = grasps[k].inverse() * pencil0;
    const Eigen::Isometry3d lift = lifted(grasps[k], kLiftM);
    std::vector<Eigen::Isometry3d> path = {lifted(grasps[k], kPreGraspAboveM), grasps[k], lift};
    for (const Eigen::Isometry3d& p : path_into_hole(lift, long_way)) path.push_back(p);
    const double room = wrist_room_along(path);
    if (room > best_room) {
      best_room = room;
      grasp_tcp_ = grasps[k];
      long_way_ = long_way;
    }
    if (room >= kWristMarginRad) break;
  }
  pencil_in_tcp_ = grasp_tcp_.inverse() * pencil0;
  motion_.reset(task_.controller().tcp_pose(), task_.robot().gripper_width());
  enter(Phase::kPreGrasp);
}

int InsertPencilOracle::grasp_mode_in_hand(InsertPencilTask& task) {
  const PencilKeyFrames& key = *task.pencil().pencil;
  const Eigen::Vector3d p =
      task.pencil_pose().inverse() * task.controller().tcp_pose().translation();
  const double along = (p - vec(key.grasp_centre)).dot(vec(key.tip_axis));
  int best = 0;
  for (int m = 1; m < kNumGraspModes; ++m) {
    if (std::fabs(along + kTowardsEraser[m] * key.grasp_half_length) <
        std::fabs(along + kTowardsEraser[best] * key.grasp_half_length))
      best = m;
  }
  return best;
}

void InsertPencilOracle::take_over_holding(double lift_m) {
  const Eigen::Isometry3d tcp = task_.controller().tcp_pose();
  const Eigen::Isometry3d pencil = task_.pencil_pose();
  pencil_in_tcp_ = tcp.inverse() * pencil;
  const Eigen::Vector3d axis = pencil.linear() * vec(task_.pencil().pencil->tip_axis);
  const Eigen::Vector3d into = -task_.hole_axis_world();
  const Eigen::Vector3d level = Eigen::Vector3d(into.x(), into.y(), 0.0).normalized();
  insert_rotation_ =
      Eigen::Quaterniond::FromTwoVectors(axis, level).toRotationMatrix() * pencil.linear();
  // The short way round unless it brings the wrist nearer its limits than the long way does
  // and closer than kWristMarginRad (the grasp is the policy's now).
  long_way_ = false;
  const double short_room = wrist_room_along(path_into_hole(tcp, false));
  if (short_room < kWristMarginRad && wrist_room_along(path_into_hole(tcp, true)) > short_room) {
    long_way_ = true;
  }
  enter(start_holding_takeover(motion_, tcp, lift_m, goal_) ? Phase::kLift
                                                            : Phase::kAbovePreInsert);
}

void InsertPencilOracle::take_over_grasping() {
  const Eigen::Isometry3d tcp = task_.controller().tcp_pose();
  enter(start_grasping_takeover(motion_, tcp, task_.robot().gripper_width(), grasp_tcp_, kOpenWidth)
            ? Phase::kDescend
            : Phase::kPreGrasp);
}

void InsertPencilOracle::enter(Phase p) {
  phase_ = p;
  phase_steps_ = 0;
}

std::array<Eigen::Isometry3d, 2> InsertPencilOracle::long_way_waypoints(
    const Eigen::Isometry3d& from, const Eigen::Isometry3d& to) {
  // The rotation from -> to the short way is `angle` about `axis`; the long way is angle - 2 pi
  // about the same axis, in thirds (each under pi, so the motion's slerps keep its direction).
  const Eigen::AngleAxisd short_way(to.linear() * from.linear().transpose());
  const double long_angle = short_way.angle() - 2.0 * M_PI;
  std::array<Eigen::Isometry3d, 2> w;
  for (int i = 0; i < 2; ++i) {
    const double a = (i + 1) / 3.0;
    w[i] = Eigen::Isometry3d::Identity();
    w[i].linear() = Eigen::AngleAxisd(a * long_angle, short_way.axis()) * from.linear();
    w[i].translation() = (1.0 - a) * from.translation() + a * to.translation();
  }
  return w;
}

std::vector<Eigen::Isometry3d> InsertPencilOracle::path_into_hole(const Eigen::Isometry3d& from,
                                                                  bool long_way) const {
  const SharpenerKeyFrames& hole = *task_.sharpener().sharpener;
  const Eigen::Isometry3d above = above_opening_tcp();
  std::vector<Eigen::Isometry3d> path;
  if (long_way) {
    for (const Eigen::Isometry3d& w : long_way_waypoints(from, above)) path.push_back(w);
  }
  path.push_back(above);
  path.push_back(tcp_for_pencil(pencil_at_depth(kPreInsertDepthM)));
  path.push_back(tcp_for_pencil(pencil_at_depth(insert_depth(hole))));
  return path;
}

double InsertPencilOracle::wrist_room_along(const std::vector<Eigen::Isometry3d>& path) {
  // The controller's IK chained along the path as the arm tracks it (every 0.1 rad / 2 cm),
  // from the arm's joints now.
  ArmController& arm = task_.controller();
  const std::vector<double>& lower = task_.robot().arm_lower_limits();
  const std::vector<double>& upper = task_.robot().arm_upper_limits();
  const std::size_t wrist = lower.size() - 1;
  std::vector<double> q = task_.robot().arm_positions(), next;
  Eigen::Isometry3d at = arm.tcp_pose();
  double room = upper[wrist] - lower[wrist];
  for (const Eigen::Isometry3d& goal : path) {
    const Eigen::Quaterniond q0(at.linear()), q1(goal.linear());
    const int n =
        1 + static_cast<int>(std::max(q0.angularDistance(q1) / 0.1,
                                      (goal.translation() - at.translation()).norm() / 0.02));
    for (int i = 1; i <= n; ++i) {
      const double a = static_cast<double>(i) / n;
      Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
      t.linear() = q0.slerp(a, q1).toRotationMatrix();
      t.translation() = (1.0 - a) * at.translation() + a * goal.translation();
      if (!arm.solve_ik(t, q, next)) return -1.0;  // stalls at a limit on the way
      q = next;
      room = std::min({room, q[wrist] - lower[wrist], upper[wrist] - q[wrist]});
    }
    at = goal;
  }
  return room;
}

Eigen::Isometry3d InsertPencilOracle::above_opening_tcp() const {
  return tcp_for_pencil(lifted(pencil_at_depth(kPreInsertDepthM), kAboveOpeningM));
}

Eigen::Isometry3d InsertPencilOracle::tcp_for_pencil(const Eigen::Isometry3d& pencil) const {
  return pencil * pencil_in_tcp_.inverse();
}

Eigen::Isometry3d InsertPencilOracle::pencil_at_depth(double depth) const {
  const PencilKeyFrames& key = *task_.pencil().pencil;
  const SharpenerKeyFrames& hole = *task_.sharpener().sharpener;
  const Eigen::Vector3d opening = task_.sharpener_pose() * vec(hole.hole_position);
  const Eigen::Vector3d out = task_.hole_axis_world();
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = insert_rotation_;
  p.translation() = opening - depth * out - insert_rotation_ * vec(key.tip_point);
  return p;
}

const char* InsertPencilOracle::phase_name() const {
  switch (phase_) {
    case Phase::kPreGrasp:
      return "pre_grasp";
    case Phase::kDescend:
      return "descend";
    case Phase::kClose:
      return "close";
    case Phase::kLift:
      return "lift";
    case Phase::kAbovePreInsert:
      return "above_pre_insert";
    case Phase::kPreInsert:
      return "pre_insert";
    case Phase::kInsert:
      return "insert";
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

double InsertPencilOracle::noise_scale() const {
  switch (phase_) {
    case Phase::kPreGrasp:
    case Phase::kLift:
    case Phase::kAbovePreInsert:
    case Phase::kPreInsert:
      return 1.0;
    case Phase::kInsert:
      return 0.5;
    default:
      return 0.0;
  }
}

Action10 InsertPencilOracle::next_action() {
  const SharpenerKeyFrames& hole = *task_.sharpener().sharpener;
  ++phase_steps_;
  switch (phase_) {
    case Phase::kPreGrasp:
      motion_.set_gripper(kOpenWidth);
      if (motion_.step_towards(lifted(grasp_tcp_, kPreGraspAboveM), 0.3, 1.5, kDt)) {
        enter(Phase::kDescend);
      }
      break;
    case Phase::kDescend:
      if (motion_.step_towards(grasp_tcp_, 0.08, 1.0, kDt) && phase_steps_ > 2) {
        enter(Phase::kClose);
      }
      break;
    case Phase::kClose:
      motion_.set_gripper(0.0);
      if (phase_steps_ >= 5 && (task_.robot().grasp_engaged() || phase_steps_ >= 10)) {
        pencil_in_tcp_ = task_.controller().tcp_pose().inverse() * task_.pencil_pose();
        goal_ = lifted(motion_.command(), kLiftM);
        enter(Phase::kLift);
      }
      break;
    case Phase::kLift:
      if (motion_.step_towards(goal_, 0.12, 1.0, kDt)) enter(Phase::kAbovePreInsert);
      break;
    case Phase::kAbovePreInsert: {
      const Eigen::Isometry3d above = above_opening_tcp();
      if (long_way_ && phase_steps_ == 1) {
        turn_waypoints_ = long_way_waypoints(motion_.command(), above);
        next_waypoint_ = 0;
      }
      if (long_way_ && next_waypoint_ < 2) {
        if (motion_.step_towards(turn_waypoints_[next_waypoint_], 0.2, 1.0, kDt)) ++next_waypoint_;
      } else if (motion_.step_towards(above, 0.2, 1.0, kDt)) {
        enter(Phase::kPreInsert);
      }
      break;
    }
    case Phase::kPreInsert:
      if (motion_.step_towards(tcp_for_pencil(pencil_at_depth(kPreInsertDepthM)), 0.06, 0.5, kDt)) {
        enter(Phase::kInsert);
      }
      break;
    case Phase::kInsert: {
      const double depth = insert_depth(hole);
      // The pencil stays gripped in the channel: the catalog's channels are 3 - 4.5 cm deep,
      // so the pencil's centre of mass is outside the opening and a released pencil pivots
      // down to ~4 cm (measured), below the 5 cm of the success test.
      if (motion_.step_towards(tcp_for_pencil(pencil_at_depth(depth)), 0.03, 0.3, kDt) &&
          phase_steps_ > 2) {
        enter(Phase::kSettle);
      }
      break;
    }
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
      if (phase_steps_ >= 10) enter(Phase::kDone);
      break;
    case Phase::kDone:
      break;
  }
  return motion_.action();
}

}  // namespace gendp::sim
