#include "core/inverse_kinematics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/init_error.h"
#include "kernels/philox.h"

namespace gendp {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Jac = Eigen::Matrix<double, 6, kIkArmDof>;

void require(bool ok, const char* field, const char* rule) {
  if (!ok) throw InitError(std::string("ik config: ") + field + " " + rule);
}

bool finite(double v) {
  return std::isfinite(v);
}

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kRestartSeed = 0x1c0ffee;

// Regularisation of the nullspace projector (see solve()).
constexpr double kProjectorEps = 1e-12;

}  // namespace

void IkConfig::validate() const {
  require(max_iterations >= 1 && max_iterations <= 100000, "max_iterations",
          "must be in [1, 100000]");
  require(finite(damping) && damping > 0, "damping", "must be finite and > 0");
  require(finite(max_damping) && max_damping >= damping, "max_damping",
          "must be finite and >= damping");
  require(finite(position_tolerance) && position_tolerance > 0, "position_tolerance",
          "must be finite and > 0");
  require(finite(rotation_tolerance) && rotation_tolerance > 0, "rotation_tolerance",
          "must be finite and > 0");
  require(finite(rotation_weight) && rotation_weight > 0, "rotation_weight",
          "must be finite and > 0");
  require(finite(max_step) && max_step > 0, "max_step", "must be finite and > 0");
  require(finite(nullspace_gain) && nullspace_gain >= 0 && nullspace_gain <= 1, "nullspace_gain",
          "must be in [0, 1]");
  require(restarts >= 0 && restarts <= 64, "restarts", "must be in [0, 64]");
}

InverseKinematics::InverseKinematics(const RobotModel& model, const std::string& tcp_link,
                                     const IkConfig& config)
    : model_(&model), config_(config), data_(model), q_work_(model.num_positions(), 0.0) {
  config_.validate();
  tcp_link_ = model.require_link(tcp_link, "the IK TCP link");
  const std::vector<int> chain = model.chain_positions(tcp_link_);
  if (static_cast<int>(chain.size()) != kIkArmDof) {
    throw InitError("robot '" + model.source() + "': the chain to IK TCP link '" + tcp_link +
                    "' has " + std::to_string(chain.size()) + " moving joints, want " +
                    std::to_string(kIkArmDof));
  }
  for (int i = 0; i < kIkArmDof; ++i) {
    arm_[i] = chain[i];
    arm_link_[i] = model.position_link(chain[i]);
    const JointLimits& lim = model.limits(chain[i]);
    lower_[i] = lim.lower;
    upper_[i] = lim.upper;
  }
  for (int l : model.chain_links(tcp_link_)) {
    if (l > 0 && model.link_joint(l).type != JointType::kFixed) {
      const int p = model.link_joint(l).position;
      for (int i = 0; i < kIkArmDof; ++i) {
        if (arm_[i] == p) chain_moving_.push_back({l, i});
      }
    }
  }
}

Eigen::Isometry3d InverseKinematics::tcp_pose(const Eigen::Isometry3d& base,
                                              std::span<const double> q) {
  if (forward_kinematics(*model_, base, q, data_).ok()) return data_.link_world[tcp_link_];
  Eigen::Isometry3d nan = Eigen::Isometry3d::Identity();
  nan.matrix().setConstant(std::numeric_limits<double>::quiet_NaN());
  return nan;
}

IkResult InverseKinematics::solve(const Eigen::Isometry3d& base, const Eigen::Vector3d& target_xyz,
                                  const Rot6d& target_rot6d, std::span<const double> q_seed,
                                  std::span<double> q_out, std::span<const double> q_rest) {
  if (!target_rot6d.allFinite()) {
    IkResult r;
    r.status = {StepCode::kNonFiniteInput, "ik: target rotation"};
    return r;
  }
  return solve(base, target_xyz, rot6d_to_matrix(target_rot6d), q_seed, q_out, q_rest);
}

InverseKinematics::Attempt InverseKinematics::descend(const Eigen::Isometry3d& base,
                                                      const Eigen::Vector3d& target_xyz,
                                                      const Eigen::Matrix3d& target_rotation,
                                                      Vec7 q, const Vec7& rest) {
  bool converged = false;
  const double w = config_.rotation_weight;
  double lambda = config_.damping;
  Vec7 best_q = q;
  double best_cost = std::numeric_limits<double>::infinity();
  double best_pos = 0, best_rot = 0;
  int iteration = 0;
  for (;; ++iteration) {
    for (int i = 0; i < kIkArmDof; ++i) q_work_[arm_[i]] = q[i];
    forward_kinematics(*model_, base, q_work_, data_);
    const Eigen::Isometry3d& tcp = data_.link_world[tcp_link_];
    Vec6 e;
    e.head<3>() = target_xyz - tcp.translation();
    const Eigen::AngleAxisd aa(target_rotation * tcp.linear().transpose());
    e.tail<3>() = aa.angle() * aa.axis();
    const double pos_err = e.head<3>().norm();
    const double rot_err = std::abs(aa.angle());
    const double cost = pos_err * pos_err + w * w * rot_err * rot_err;
    if (cost < best_cost) {
      best_cost = cost;
      best_q = q;
      best_pos = pos_err;
      best_rot = rot_err;
      lambda = std::max(config_.damping, lambda * 0.5);
    } else {
      // The last step made things worse: go back to the best point, damp harder.
      lambda = std::min(config_.max_damping, lambda * 2.0);
      q = best_q;
      for (int i = 0; i < kIkArmDof; ++i) q_work_[arm_[i]] = q[i];
      forward_kinematics(*model_, base, q_work_, data_);
      e.head<3>() = target_xyz - data_.link_world[tcp_link_].translation();
      const Eigen::AngleAxisd back(target_rotation *
                                   data_.link_world[tcp_link_].linear().transpose());
      e.tail<3>() = back.angle() * back.axis();
    }
    if (best_pos <= config_.position_tolerance && best_rot <= config_.rotation_tolerance) {
      converged = true;
      break;
    }
    if (iteration >= config_.max_iterations) break;

    const Eigen::Vector3d p = data_.link_world[tcp_link_].translation();
    Jac jac = Jac::Zero();
    for (const auto& [link, col] : chain_moving_) {
      jac.col(col) += joint_motion_column(*model_, data_, link, p);
    }
    jac.bottomRows<3>() *= w;
    e.tail<3>() *= w;

    // Solve, then freeze joints that sit at a limit and are pushed outwards; solve again.
    Vec7 dq;
    std::array<bool, kIkArmDof> frozen{};
    for (int pass = 0; pass < 2; ++pass) {
      Jac jm = jac;
      for (int i = 0; i < kIkArmDof; ++i) {
        if (frozen[i]) jm.col(i).setZero();
      }
      // Only vector right-hand sides below: Eigen's matrix-RHS solves go through its GEMM
      // kernels, which is wasted machinery at 6 x 7.
      const Eigen::Matrix<double, 6, 6> jjt = jm * jm.transpose();
      const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> damped(
          jjt + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity());
      // Nullspace projector from a (nearly) undamped inverse: its eigenvalues eps / (s^2 + eps)
      // stay in [0, 1] even at singularities, and unlike the damped one it does not leak the
      // rest-pose pull into the task (which would leave a residual error). The rest pull also
      // shrinks with the damping: after a rejected step it must not repeat the same
      // (second-order) error increase at every retry.
      const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> undamped(
          jjt + kProjectorEps * Eigen::Matrix<double, 6, 6>::Identity());
      const Vec7 pull = config_.nullspace_gain * (config_.damping / lambda) * (rest - q);
      const Vec6 jpull = jm * pull;
      const Vec6 task = damped.solve(e);
      const Vec6 back = undamped.solve(jpull);
      dq = jm.transpose() * task + pull - jm.transpose() * back;
      bool changed = false;
      for (int i = 0; i < kIkArmDof; ++i) {
        if (frozen[i]) {
          dq[i] = 0;
        } else if ((q[i] >= upper_[i] && dq[i] > 0) || (q[i] <= lower_[i] && dq[i] < 0)) {
          frozen[i] = true;
          changed = true;
        }
      }
      if (!changed) break;
      if (pass == 1) {
        for (int i = 0; i < kIkArmDof; ++i) {
          if (frozen[i]) dq[i] = 0;
        }
      }
    }
    const double largest = dq.cwiseAbs().maxCoeff();
    if (largest > config_.max_step) dq *= config_.max_step / largest;
    q = (q + dq).cwiseMax(lower_).cwiseMin(upper_);
  }

  return {best_q, best_pos, best_rot, iteration, converged};
}

IkResult InverseKinematics::solve(const Eigen::Isometry3d& base, const Eigen::Vector3d& target_xyz,
                                  const Eigen::Matrix3d& target_rotation,
                                  std::span<const double> q_seed, std::span<double> q_out,
                                  std::span<const double> q_rest) {
  IkResult result;
  const auto n = static_cast<std::size_t>(model_->num_positions());
  if (q_seed.size() != n || q_out.size() != n || (!q_rest.empty() && q_rest.size() != n)) {
    result.status = {StepCode::kBadInput, "ik: q size != model positions"};
    return result;
  }
  if (!target_xyz.allFinite() || !target_rotation.allFinite() || !base.matrix().allFinite()) {
    result.status = {StepCode::kNonFiniteInput, "ik: target or base pose"};
    return result;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(q_seed[i]) || (!q_rest.empty() && !std::isfinite(q_rest[i]))) {
      result.status = {StepCode::kNonFiniteInput, "ik: seed or rest configuration"};
      return result;
    }
  }
  std::copy(q_seed.begin(), q_seed.end(), q_work_.begin());
  Vec7 q, rest;
  for (int i = 0; i < kIkArmDof; ++i) {
    q[i] = std::clamp(q_seed[arm_[i]], lower_[i], upper_[i]);
    rest[i] = std::clamp(q_rest.empty() ? q_seed[arm_[i]] : q_rest[arm_[i]], lower_[i], upper_[i]);
  }

  Attempt best = descend(base, target_xyz, target_rotation, q, rest);
  int iterations = best.iterations;
  // Restarts (only when the seed's basin fails): the centre of the limits, then
  // deterministic Philox perturbations of the seed by up to +-25 % of each joint's range.
  for (int k = 0; k < config_.restarts && !best.converged; ++k) {
    Vec7 start = q;
    if (k == 0) {
      for (int i = 0; i < kIkArmDof; ++i) {
        if (std::isfinite(lower_[i]) && std::isfinite(upper_[i]))
          start[i] = 0.5 * (lower_[i] + upper_[i]);
      }
    } else {
      std::array<std::uint32_t, kIkArmDof> words{};
      kernels::philox_uint32(kRestartSeed, static_cast<std::uint64_t>(k), 0, words);
      for (int i = 0; i < kIkArmDof; ++i) {
        const double range = std::isfinite(upper_[i] - lower_[i]) ? upper_[i] - lower_[i] : 2 * kPi;
        const double u = (static_cast<double>(words[i]) + 0.5) * 0x1p-32;  // (0, 1)
        start[i] = std::clamp(q[i] + (u - 0.5) * 0.5 * range, lower_[i], upper_[i]);
      }
    }
    const Attempt a = descend(base, target_xyz, target_rotation, start, rest);
    iterations += a.iterations;
    const double w2 = config_.rotation_weight * config_.rotation_weight;
    if (a.converged ||
        a.pos * a.pos + w2 * a.rot * a.rot < best.pos * best.pos + w2 * best.rot * best.rot) {
      best = a;
    }
  }
  const Vec7& best_q = best.q;
  for (int i = 0; i < kIkArmDof; ++i) q_work_[arm_[i]] = best_q[i];
  std::copy(q_work_.begin(), q_work_.end(), q_out.begin());
  result.converged = best.converged;
  result.iterations = iterations;
  result.position_error = best.pos;
  result.rotation_error = best.rot;
  return result;
}

}  // namespace gendp
