#pragma once
// Privileged-state oracle for Hang Mug: reads the mug's and the tree's poses and key frames
// and commands 10 Hz TCP targets through the task's controller:
//   approach above the rim -> descend -> close (wait for the grasp) -> lift -> turn the mug
//   and carry it so the handle opening sits beyond the branch tip, the handle plane across the
//   branch -> slide the handle along the branch -> lower onto it -> open -> retreat -> settle.
// Grasp modes (variety in the demonstrations): the rim is gripped opposite the handle
// (mode 0) or 35 degrees to either side of that (modes 1, 2); the mode also varies the point
// along the branch where the mug is hung. The grasp itself comes from the fingers' contacts
// (and the robot's grasp assist, which only engages when both fingers touch the mug).
#include <Eigen/Geometry>

#include "sim_bullet/oracle_motion.h"
#include "sim_bullet/task_hang_mug.h"

namespace gendp::sim {

class HangMugOracle {
 public:
  static constexpr int kNumGraspModes = 3;
  HangMugOracle(HangMugTask& task, int grasp_mode);

  // Carry on from the current state with the mug already in the hand (a policy's grasp, for
  // the eval's oracle takeover): the mug is measured in the hand as after the oracle's own
  // grasp, the command starts at the measured TCP with the fingers closing, and the next
  // action heads for the pre-hang pose. With lift_m > 0 (a mug gripped but not yet lifted
  // clear of the table) the hand first rises lift_m straight up, as after the oracle's grasp.
  // Call before the first next_action.
  void take_over_holding(double lift_m = 0.0);
  // Carry on from the current state with the mug not in the hand (a policy reaching for it or
  // fumbling the grasp): the oracle constructed now has planned its grasp on the mug where it
  // stands now; from a TCP already above that grasp point (above_grasp, oracle_motion.h) the
  // hand opens and descends straight onto it, from anywhere else it goes through the pre-grasp
  // pose above. Call before the first next_action.
  void take_over_grasping();
  // The grasp mode whose rim point (the angle around the rim) is nearest to where the TCP
  // holds the mug now: the hang point a takeover pairs with the policy's grasp, as the
  // demonstrations pair them.
  static int grasp_mode_in_hand(HangMugTask& task);
  // The next policy action (call once per policy step, before task.step).
  Action10 next_action();
  bool finished() const { return phase_ == Phase::kDone; }
  const char* phase_name() const;
  int grasp_mode() const { return mode_; }
  // How much of the demonstration noise (sim::ActionNoise) the current phase takes: full
  // while reaching and carrying, half while threading and lowering onto the branch (a
  // handle's ~1 cm clearance), none while descending onto the rim, closing and letting go.
  double noise_scale() const;
  // The planned mug pose on the branch and the point of the handle opening (mug frame) that
  // is put on the branch's centre line.
  const Eigen::Isometry3d& hang_pose() const { return hang_mug_; }
  const Eigen::Vector3d& thread_point() const { return thread_point_; }

 private:
  enum class Phase {
    kPreGrasp,
    kDescend,
    kClose,
    kLift,
    kAbovePreHang,
    kPreHang,
    kThread,
    kLower,
    kTilt,
    kOpen,
    kRetreat,
    kSettle,
    kDone
  };
  void enter(Phase p);
  void start_tilt();
  Eigen::Isometry3d tcp_for_mug(const Eigen::Isometry3d& mug) const;

  HangMugTask& task_;
  int mode_;
  Phase phase_ = Phase::kPreGrasp;
  int phase_steps_ = 0;
  MotionGenerator motion_;
  Eigen::Isometry3d goal_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d grasp_tcp_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d mug_in_tcp_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d hang_mug_ = Eigen::Isometry3d::Identity();  // mug pose on the branch
  Eigen::Vector3d branch_dir_ = Eigen::Vector3d::UnitX();
  Eigen::Vector3d thread_point_ = Eigen::Vector3d::Zero();  // mug frame, on the branch
  // Tilt before the release: the mug pose when the handle touched the branch, the point of
  // the branch's centre line it turns about (world) and the angle to its hanging balance.
  Eigen::Isometry3d tilt_start_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d tilt_pivot_ = Eigen::Vector3d::Zero();
  double tilt_angle_ = 0.0;
};

}  // namespace gendp::sim
