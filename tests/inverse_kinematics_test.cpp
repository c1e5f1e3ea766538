#include "core/inverse_kinematics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/robot_test_assets.h"

namespace gendp {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

template <class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

// Gripper pointing down (TCP z = -world z), turned by yaw about the world z.
Eigen::Matrix3d down(double yaw) {
  Eigen::Matrix3d flip;
  flip << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * flip;
}

class PandaIk : public ::testing::Test {
 protected:
  RobotModel model = RobotModel::from_urdf_file(test::panda_urdf_path());
  std::vector<double> ready{test::kPandaReady.begin(), test::kPandaReady.end()};

  // Pose error measured with the model's own FK (not the solver's report).
  void measure(const std::vector<double>& q, const Eigen::Isometry3d& base,
               const Eigen::Vector3d& xyz, const Eigen::Matrix3d& rot, double* pos, double* ang) {
    RobotData data(model);
    ASSERT_TRUE(forward_kinematics(model, base, q, data).ok());
    const Eigen::Isometry3d& tcp = data.link_world[model.find_link("panda_tcp")];
    *pos = (tcp.translation() - xyz).norm();
    *ang = Eigen::AngleAxisd(rot * tcp.linear().transpose()).angle();
  }

  bool within_limits(const std::vector<double>& q) {
    for (int i = 0; i < model.num_positions(); ++i) {
      if (q[i] < model.limits(i).lower || q[i] > model.limits(i).upper) return false;
    }
    return true;
  }
};

TEST_F(PandaIk, ReachesAGridOfTabletopTargetsWithin2mmAnd1Degree) {
  InverseKinematics ik(model, "panda_tcp");
  int total = 0, success = 0;
  double worst_pos = 0, worst_ang = 0;
  int worst_iterations = 0;
  std::vector<double> q(8);
  for (double x = 0.30; x <= 0.601; x += 0.075) {
    for (double y = -0.30; y <= 0.301; y += 0.075) {
      for (double z = 0.05; z <= 0.501; z += 0.075) {
        for (double yaw : {-kPi / 2, -kPi / 4, 0.0, kPi / 4, kPi / 2}) {
          const Eigen::Vector3d xyz(x, y, z);
          const IkResult r = ik.solve(Eigen::Isometry3d::Identity(), xyz, down(yaw), ready, q);
          ASSERT_TRUE(r.status.ok());
          ASSERT_TRUE(within_limits(q));
          double pos = 0, ang = 0;
          measure(q, Eigen::Isometry3d::Identity(), xyz, down(yaw), &pos, &ang);
          EXPECT_NEAR(pos, r.position_error, 1e-9);
          ++total;
          if (pos <= 2e-3 && ang <= 1 * kDeg) ++success;
          worst_pos = std::max(worst_pos, pos);
          worst_ang = std::max(worst_ang, ang);
          worst_iterations = std::max(worst_iterations, r.iterations);
        }
      }
    }
  }
  std::printf(
      "[ IK grid ] %d/%d targets within 2 mm / 1 deg (%.1f %%); worst %.3g mm, %.3g "
      "deg; max iterations %d\n",
      success, total, 100.0 * success / total, worst_pos * 1e3, worst_ang / kDeg, worst_iterations);
  EXPECT_EQ(success, total);
  EXPECT_LE(worst_iterations, 60);
}

TEST_F(PandaIk, ReachesPosesOfRandomConfigurationsFromTheReadyPose) {
  // Targets are FK of random in-limit configurations, so every one is reachable.
  InverseKinematics ik(model, "panda_tcp");
  std::mt19937 rng(9);
  RobotData data(model);
  int total = 0, success = 0;
  double worst_pos = 0, worst_ang = 0;
  std::vector<double> q(8), truth(8);
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(0.2, -0.5, 0.0);
  base.linear() = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int trial = 0; trial < 200; ++trial) {
    for (int i = 0; i < 8; ++i) {
      // Stay 10 % inside the limits and near the seed's half of the space.
      const double lo = model.limits(i).lower, hi = model.limits(i).upper;
      std::uniform_real_distribution<double> u(0.5 * (ready[i] + lo) + 0.05 * (hi - lo),
                                               0.5 * (ready[i] + hi) - 0.05 * (hi - lo));
      truth[i] = u(rng);
    }
    forward_kinematics(model, base, truth, data);
    const Eigen::Isometry3d target = data.link_world[model.find_link("panda_tcp")];
    const IkResult r =
        ik.solve(base, target.translation(), matrix_to_rot6d(target.linear()), ready, q);
    ASSERT_TRUE(r.status.ok());
    ASSERT_TRUE(within_limits(q));
    double pos = 0, ang = 0;
    measure(q, base, target.translation(), target.linear(), &pos, &ang);
    ++total;
    if (pos <= 2e-3 && ang <= 1 * kDeg) ++success;
    worst_pos = std::max(worst_pos, pos);
    worst_ang = std::max(worst_ang, ang);
  }
  std::printf(
      "[ IK random ] %d/%d reachable poses within 2 mm / 1 deg (%.1f %%); worst %.3g "
      "mm, %.3g deg\n",
      success, total, 100.0 * success / total, worst_pos * 1e3, worst_ang / kDeg);
  EXPECT_GE(success, 0.99 * total);
}

TEST_F(PandaIk, TracksAPathWithoutJumps) {
  // 1 cm steps along a line, each solve seeded by the previous answer (the controller's use).
  InverseKinematics ik(model, "panda_tcp");
  std::vector<double> q = ready, next(8);
  for (int k = 0; k <= 40; ++k) {
    const Eigen::Vector3d xyz(0.35 + 0.005 * k, -0.2 + 0.01 * k, 0.3);
    const IkResult r = ik.solve(Eigen::Isometry3d::Identity(), xyz, down(0.0), q, next);
    ASSERT_TRUE(r.converged) << k;
    double jump = 0;
    for (int i = 0; i < 7; ++i) jump = std::max(jump, std::abs(next[i] - q[i]));
    if (k > 0) {
      EXPECT_LT(jump, 0.1) << k;
    }
    q = next;
  }
}

TEST_F(PandaIk, UnreachableTargetsStayWithinLimitsAndReportFailure) {
  InverseKinematics ik(model, "panda_tcp");
  std::vector<double> q(8);
  const IkResult r =
      ik.solve(Eigen::Isometry3d::Identity(), Eigen::Vector3d(2.0, 0, 0.3), down(0), ready, q);
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(within_limits(q));
  EXPECT_GT(r.position_error, 0.5);
  EXPECT_LE(r.iterations, (1 + IkConfig{}.restarts) * IkConfig{}.max_iterations);
  IkConfig no_restarts;
  no_restarts.restarts = 0;
  InverseKinematics local(model, "panda_tcp", no_restarts);
  EXPECT_LE(
      local.solve(Eigen::Isometry3d::Identity(), Eigen::Vector3d(2.0, 0, 0.3), down(0), ready, q)
          .iterations,
      no_restarts.max_iterations);
  // Fingers come from the seed.
  EXPECT_EQ(q[7], ready[7]);
  // A seed outside the limits is clamped first.
  std::vector<double> wild = ready;
  wild[3] = 1.0;  // q4 must be negative
  ik.solve(Eigen::Isometry3d::Identity(), Eigen::Vector3d(0.4, 0, 0.3), down(0), wild, q);
  EXPECT_TRUE(within_limits(q));
}

TEST_F(PandaIk, HundredSolvesDoNotAllocate) {
  InverseKinematics ik(model, "panda_tcp");
  std::vector<double> q = ready, out(8);
  test::AllocCounter counter;
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d xyz(0.3 + 0.003 * k, 0.1 * std::sin(0.1 * k), 0.2 + 0.002 * k);
    Rot6d r6 = matrix_to_rot6d(down(0.01 * k));
    ik.solve(Eigen::Isometry3d::Identity(), xyz, r6, q, out);
    q.swap(out);
  }
  ik.solve(Eigen::Isometry3d::Identity(), Eigen::Vector3d(3, 3, 3), down(0), q, out);
  EXPECT_EQ(counter.allocations(), 0u);
}

TEST_F(PandaIk, BadArgumentsAndConfigs) {
  InverseKinematics ik(model, "panda_tcp");
  std::vector<double> q(8), short_q(7);
  EXPECT_EQ(
      ik.solve(Eigen::Isometry3d::Identity(), Eigen::Vector3d(0.4, 0, 0.3), down(0), short_q, q)
          .status.code,
      StepCode::kBadInput);
  EXPECT_EQ(ik.solve(Eigen::Isometry3d::Identity(), Eigen::Vector3d(NAN, 0, 0.3), down(0), ready, q)
                .status.code,
            StepCode::kNonFiniteInput);
  EXPECT_NE(error_of([&] {
              InverseKinematics(model, "panda_nose");
            }).find("no link named 'panda_nose' (the IK TCP link)"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              InverseKinematics(model, "panda_link5");
            }).find("has 5 moving joints, want 7"),
            std::string::npos);
  IkConfig c;
  c.damping = 0;
  EXPECT_NE(error_of([&] { c.validate(); }).find("damping"), std::string::npos);
  c = {};
  c.max_iterations = 0;
  EXPECT_NE(error_of([&] { c.validate(); }).find("max_iterations"), std::string::npos);
  c = {};
  c.nullspace_gain = 2;
  EXPECT_NE(error_of([&] { InverseKinematics(model, "panda_tcp", c); }).find("nullspace_gain"),
            std::string::npos);
}

}  // namespace
}  // namespace gendp
