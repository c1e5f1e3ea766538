#pragma once
// Privileged-state oracle for Insert Pencil: reads the pencil's and the sharpener's poses and
// key frames and commands 10 Hz TCP targets through the task's controller:
//   approach above the pencil -> descend -> close (wait for the grasp) -> lift -> turn the
//   pencil so its tip points into the hole and carry it in front of the opening -> push it
//   along the hole axis into the channel -> hold it there (see oracle_insert_pencil.cpp: a
//   released pencil pivots out of the catalog's short channels). The kOpen / kRetreat
//   phases are kept for sharpeners with deeper channels but not used now.
// Grasp modes: the pencil is gripped on its body 30 %, 50 % or 65 % of the graspable half
// length from its centre towards the eraser (modes 0, 1, 2). The pencil's two ends look alike
// geometrically; the oracle knows which end is the tip from the key frames. The grasp comes
// from the fingers' contacts (and the robot's grasp assist, which only engages when both
// fingers touch the pencil).
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "sim_bullet/oracle_motion.h"
#include "sim_bullet/task_insert_pencil.h"

namespace gendp::sim {

class InsertPencilOracle {
 public:
  static constexpr int kNumGraspModes = 3;
  // The fingers' opening before a grasp (oracle revision 2): ~3 cm of play either side of the
  // pencil, so that the policies' grasps catch pencils they miss by 11-15 mm across the axis.
  // With 3 cm (revision 1) those grasps closed on nothing; 7 cm on twin revision 2 caught them
  // but closed on pencils turned tens of degrees and carried them askew
  // (results/experiments/insert_pencil_wide_open/), which the aligning pads of twin revision 3
  // square (results/experiments/insert_pencil_aligning_pads/).
  static constexpr double kOpenWidth = 0.07;
  // Room the planned grasp and turn leave the wrist (joint 7) at its limits all the way into
  // the hole, where one of them allows it (oracle revision 3). Revision 2 ran demonstrations up
  // to joint 7's limit (2.899 of 2.8973 rad), and the policies, a little off, drove the arm
  // against it in 23 of 100 evaluation episodes (twin revision 4, where the arm stalls there).
  static constexpr double kWristMarginRad = 0.4;
  InsertPencilOracle(InsertPencilTask& task, int grasp_mode);

  // Carry on from the current state with the pencil in the hand (a policy's grasp, for the
  // oracle takeover): the pencil is measured in the hand, the inserted pose turns its measured
  // axis onto the hole's (levelled, as the oracle's own flat grasp gives it), and the next
  // action heads for the pre-insert pose; with lift_m > 0 (gripped, not yet lifted clear) the
  // hand first rises lift_m. Call before the first next_action.
  void take_over_holding(double lift_m = 0.0);
  // Carry on with the pencil not in the hand: the grasp planned on the pencil where it lies
  // now (this oracle constructed now); straight down onto it from a TCP already above the
  // grasp point (above_grasp, oracle_motion.h), else through the pre-grasp pose. Call before the
  // first next_action.
  void take_over_grasping();
  // The grasp mode whose point along the pencil is nearest to the TCP's now.
  static int grasp_mode_in_hand(InsertPencilTask& task);

  Action10 next_action();
  bool finished() const { return phase_ == Phase::kDone; }
  const char* phase_name() const;
  int grasp_mode() const { return mode_; }
  // How much of the demonstration noise (sim::ActionNoise) the current phase takes: full
  // while reaching and carrying, half while inserting, none while descending onto the
  // pencil, closing and once it is in (the pencil stays gripped).
  double noise_scale() const;

 private:
  enum class Phase {
    kPreGrasp,
    kDescend,
    kClose,
    kLift,
    kAbovePreInsert,
    kPreInsert,
    kInsert,
    kOpen,
    kRetreat,
    kSettle,
    kDone
  };
  void enter(Phase p);
  Eigen::Isometry3d tcp_for_pencil(const Eigen::Isometry3d& pencil) const;
  Eigen::Isometry3d pencil_at_depth(double depth) const;  // tip `depth` inside the opening
  // The TCP where the turn ends: the pencil in front of the opening, kAboveOpeningM higher.
  Eigen::Isometry3d above_opening_tcp() const;
  // The TCP poses from `from` (the pencil lifted in the hand, held as pencil_in_tcp_) to the
  // pencil in the hole: the turn (`long_way`: two waypoints the long way round), above the
  // opening, in front of it, inside.
  std::vector<Eigen::Isometry3d> path_into_hole(const Eigen::Isometry3d& from, bool long_way) const;
  // The least distance of joint 7 to its limits along `path` from the arm's joints now (the
  // controller's IK chained as the arm tracks it); -1 where the IK stalls on the way.
  double wrist_room_along(const std::vector<Eigen::Isometry3d>& path);
  // Two poses a third and two thirds of the way from `from` to `to`, turning the long way.
  static std::array<Eigen::Isometry3d, 2> long_way_waypoints(const Eigen::Isometry3d& from,
                                                             const Eigen::Isometry3d& to);

  InsertPencilTask& task_;
  int mode_;
  Phase phase_ = Phase::kPreGrasp;
  int phase_steps_ = 0;
  MotionGenerator motion_;
  Eigen::Isometry3d goal_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d grasp_tcp_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d pencil_in_tcp_ = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d insert_rotation_ = Eigen::Matrix3d::Identity();  // pencil, when inserted
  bool long_way_ = false;  // turn the pencil the long way round (through turn_waypoints_)
  std::array<Eigen::Isometry3d, 2> turn_waypoints_{};
  int next_waypoint_ = 0;
};

}  // namespace gendp::sim
