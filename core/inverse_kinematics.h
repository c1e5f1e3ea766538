#pragma once
// Damped-least-squares inverse kinematics of a 7-DoF arm's TCP (Eigen, fixed-size matrices).
//
// Target: a world-frame TCP pose given as xyz + rotation matrix, or xyz + 6-D rotation (the
// policy's action block, core/rotation_repr.h). From the seed configuration, each iteration:
//   e   = [p* - p ; log(R* R^T)]                      (position m, rotation vector rad, world)
//   J   = 6 x 7 geometric TCP Jacobian over the chain's free joints (joints at a limit that e
//         pushes further out are frozen: their column is zeroed)
//   dq  = J^T (J J^T + lambda^2 I)^-1 e  +  (I - J^+ J) k (q_rest - q)       (J^+ = DLS inverse)
//   dq scaled so max |dq_i| <= max_step; q = clamp(q + dq, lower, upper)
// until |p* - p| <= position_tolerance and the rotation angle <= rotation_tolerance, or
// max_iterations. The nullspace term pulls towards q_rest (default: the seed) so a tracking
// controller does not wander in the arm's redundant direction. When an iteration does not
// reduce the weighted error, lambda is doubled for the next (Levenberg-Marquardt style), and
// halved again (down to `damping`) after a successful one.
//
// Other positions of the model (the fingers) are copied from the seed. Joint limits are
// always respected: every returned q is within [lower, upper].
//
// Restarts: a descent from the seed can stall with joints pinned at their limits. If it does
// not converge, up to `restarts` more descents start from the centre of the limits and then
// from deterministic (Philox, fixed key) perturbations of the seed by up to +-25 % of each
// joint's range; the first that converges, else the one with the least error, is returned.
// Iterations are bounded by (1 + restarts) * max_iterations; the rest pose stays the seed.
//
// The solver owns its workspace (RobotData), so solve() is not const and one solver serves
// one thread; it allocates nothing per call. Errors at init (InitError): the TCP link is
// missing, the chain from the root to it does not have exactly 7 moving joints, a config
// field is invalid.
// First, before Eigen: silences GCC 12's false AVX-512 warnings (see kernels/simd.h).
#include "kernels/simd.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/robot_model.h"
#include "core/rotation_repr.h"

namespace gendp {

inline constexpr int kIkArmDof = 7;

struct IkConfig {
  int max_iterations = 200;
  double damping = 0.01;  // lambda (in units of the error)
  double max_damping = 1.0;
  double position_tolerance = 1e-4;  // m
  double rotation_tolerance = 1e-3;  // rad
  double rotation_weight = 0.3;      // m per rad in the task-space error
  double max_step = 0.2;             // rad per iteration and joint
  double nullspace_gain = 0.05;
  // Extra descents when the one from the seed does not converge (see solve()); 0 = never
  // leave the seed's basin (a tracking controller may prefer that).
  int restarts = 4;
  void validate() const;  // InitError naming the field
};

struct IkResult {
  bool converged = false;
  int iterations = 0;
  double position_error = 0;  // m, at the returned q
  double rotation_error = 0;  // rad
  StepStatus status;          // kBadInput / kNonFiniteInput for bad arguments
};

class InverseKinematics {
 public:
  InverseKinematics(const RobotModel& model, const std::string& tcp_link,
                    const IkConfig& config = {});

  const RobotModel& model() const { return *model_; }
  int tcp_link() const { return tcp_link_; }
  // Model position indices of the 7 chain joints, root first.
  const std::array<int, kIkArmDof>& arm_positions() const { return arm_; }

  // q_seed and q_out: model.num_positions() entries (may alias). q_rest: empty = the seed, or
  // num_positions() entries. base: the arm's world pose.
  IkResult solve(const Eigen::Isometry3d& base, const Eigen::Vector3d& target_xyz,
                 const Eigen::Matrix3d& target_rotation, std::span<const double> q_seed,
                 std::span<double> q_out, std::span<const double> q_rest = {});
  IkResult solve(const Eigen::Isometry3d& base, const Eigen::Vector3d& target_xyz,
                 const Rot6d& target_rot6d, std::span<const double> q_seed, std::span<double> q_out,
                 std::span<const double> q_rest = {});

  // TCP world pose for q (uses the solver's workspace; no allocation).
  Eigen::Isometry3d tcp_pose(const Eigen::Isometry3d& base, std::span<const double> q);

 private:
  using Vec7 = Eigen::Matrix<double, kIkArmDof, 1>;
  struct Attempt {
    Vec7 q;
    double pos = 0, rot = 0;
    int iterations = 0;
    bool converged = false;
  };
  // One damped-least-squares descent from `q` (within limits).
  Attempt descend(const Eigen::Isometry3d& base, const Eigen::Vector3d& target_xyz,
                  const Eigen::Matrix3d& target_rotation, Vec7 q, const Vec7& rest);

  const RobotModel* model_;
  IkConfig config_;
  int tcp_link_ = -1;
  std::array<int, kIkArmDof> arm_{};
  std::array<int, kIkArmDof> arm_link_{};  // link moved by each chain joint
  Eigen::Matrix<double, kIkArmDof, 1> lower_, upper_;
  std::vector<std::pair<int, int>> chain_moving_;  // (moving link on the chain, arm column)
  RobotData data_;
  std::vector<double> q_work_;  // sized at init
};

}  // namespace gendp
