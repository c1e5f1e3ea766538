#pragma once
// Noise injected into an oracle's commands while it demonstrates (DART: Laskey, Lee, Fox,
// Dragan, Goldberg, "DART: Noise Injection for Robust Imitation Learning", CoRL 2017).
//
// The oracle's clean command is what the episode records as the action; the task executes a
// copy whose TCP position is offset. The demonstrations then visit states off the oracle's
// path, each labelled with the command that leads back to it: the corrections a policy needs
// once its own errors have moved it off that path (a policy trained on clean demonstrations
// has seen none of those states).
//
// The offset is a per-axis AR(1) process at the policy rate,
//   o_t = rho * o_{t-1} + sqrt(1 - rho^2) * sigma * n_t,   n_t ~ N(0, I) (Philox, below),
// starting at o_0 = 0 (its sd grows as sigma * sqrt(1 - rho^(2t)), 88 % of sigma after 10
// steps at rho = 0.9) towards standard deviation sigma per axis, with correlation time
// ~1 / (1 - rho) steps (a slow drift, like a policy's, not jitter the controller would
// filter out). The executed offset is g_t * o_t, where the gain g_t moves towards the
// oracle's per-phase scale by at most kGainStep per step, so switching phases never makes
// the arm jump; the scale is 0 in phases that need precision the oracle cannot recover from
// (closing on a rim, letting go), so the first 1 / kGainStep steps of such a phase still
// carry a shrinking part of the offset.
//
// Not every label is the clean oracle's: the oracles read measured state at a few points
// (Hang Mug: the mug in the hand after the grasp, the handle's contact with the branch that
// ends the lowering, from which the tilt is planned), so the phases after those points
// depend on where the noise had put the arm. Only successful runs become demonstrations.
// n_t is element 3t..3t+2 of Philox stream kActionNoiseStream under the episode's seed: an
// episode stays a pure function of (task, config, seed).
#include <cstdint>

#include <Eigen/Core>

#include "sim_bullet/arm_controller.h"

namespace gendp::sim {

struct ActionNoiseConfig {
  double position_sigma_m = 0.0;  // stationary sd per axis of the TCP offset, in [0, 0.05]; 0 = off
  double correlation = 0.9;       // rho per 10 Hz step, in [0, 1)
  bool enabled() const { return position_sigma_m > 0.0; }
  void validate() const;  // InitError naming the field
};

class ActionNoise {
 public:
  static constexpr std::uint64_t kActionNoiseStream = 0x44415254;  // "DART"
  static constexpr double kGainStep = 0.25;

  ActionNoise(const ActionNoiseConfig& config, std::uint64_t seed);
  // The action to execute for the oracle's `clean` one this step; `scale` in [0, 1] is the
  // oracle's noise scale (sim::OracleRollout passes the one of the phase the oracle is in
  // after computing `clean`). Call once per policy step.
  Action10 perturb(const Action10& clean, double scale);
  // The offset added by the last perturb call (m, world frame).
  const Eigen::Vector3d& last_offset() const { return applied_; }

 private:
  ActionNoiseConfig config_;
  std::uint64_t seed_;
  std::uint64_t step_ = 0;
  double gain_ = 0.0;
  Eigen::Vector3d state_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d applied_ = Eigen::Vector3d::Zero();
};

}  // namespace gendp::sim
