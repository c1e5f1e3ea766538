#include "sim_bullet/robot_body.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "core/robot_model.h"
#include "sim_bullet/arm_controller.h"
#include "sim_bullet/oracle_hang_mug.h"
#include "sim_bullet/scene.h"
#include "sim_bullet/task.h"
#include "sim_bullet/task_hang_mug.h"

namespace gendp::sim {
namespace {

const std::vector<double> kHome = {0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398};

Eigen::Isometry3d iso(const BodyPose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const auto& q = p.orientation_xyzw;
  t.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position[0], p.position[1], p.position[2]);
  return t;
}

struct Rig {
  explicit Rig(double hz = 250.0, const ArmControllerConfig& cc = {}) {
    PhysicsSceneConfig sc;
    sc.world.step_hz = hz;
    scene = std::make_unique<PhysicsScene>(sc);
    RobotBodyConfig rc;
    rc.urdf_path = default_robot_urdf();
    rc.base_pose.position = {-0.5, 0.0, 0.0};
    robot = std::make_unique<RobotBody>(scene->world(), rc);
    robot->reset_arm(kHome);
    controller = std::make_unique<ArmController>(*scene, *robot, rc.urdf_path, cc);
  }
  ~Rig() {
    controller.reset();
    robot.reset();
    scene.reset();
  }
  std::unique_ptr<PhysicsScene> scene;
  std::unique_ptr<RobotBody> robot;
  std::unique_ptr<ArmController> controller;
};

TEST(RobotBody, BuildsThePandaFromItsUrdf) {
  Rig rig;
  EXPECT_EQ(rig.robot->num_arm_joints(), 7);
  EXPECT_EQ(rig.robot->num_finger_joints(), 2);
  EXPECT_NEAR(rig.robot->max_gripper_width(), 0.08, 1e-12);
  EXPECT_EQ(rig.robot->arm_joint_names().front(), "panda_joint1");
  EXPECT_EQ(rig.robot->arm_joint_names().back(), "panda_joint7");
  EXPECT_NEAR(rig.robot->arm_lower_limits()[3], -3.0718, 1e-9);
  EXPECT_NEAR(rig.robot->arm_upper_limits()[5], 3.7525, 1e-9);
}

// A target half a turn about the TCP z from where the TCP is (what a policy that cannot tell
// the two finger orders apart may sample) is the same grasp: the wrist does not spin. The
// literal controller (symmetric_gripper off) turns joint 7 by about pi for the same targets.
TEST(ArmController, AHalfTurnedTargetDoesNotSpinTheWrist) {
  for (const bool symmetric : {true, false}) {
    ArmControllerConfig cc;
    cc.symmetric_gripper = symmetric;
    Rig rig(250.0, cc);
    const Eigen::Isometry3d start = rig.controller->tcp_pose();
    const double q7 = rig.robot->arm_positions()[6];
    const Eigen::Matrix3d turned = start.linear() * Eigen::Vector3d(-1, -1, 1).asDiagonal();
    for (int k = 0; k < 10; ++k)
      rig.controller->apply(make_action(start.translation(), turned, 0.04));
    const Eigen::Isometry3d end = rig.controller->tcp_pose();
    const double wrist_turn = std::fabs(rig.robot->arm_positions()[6] - q7);
    EXPECT_LT((end.translation() - start.translation()).norm(), 0.005) << symmetric;
    if (symmetric) {
      EXPECT_LT(wrist_turn, 0.02);
      EXPECT_LT(Eigen::AngleAxisd(start.linear().transpose() * end.linear()).angle(), 0.02);
    } else {
      EXPECT_GT(wrist_turn, 2.0);
    }
  }
}

// A target the wrist cannot follow (the TCP turned about its z past joint 7's range) stalls the
// arm at the limit; it does not jump the arm into another IK solution within a tick (twin
// revision 4). The revision-3 controller (IK restarts) does, for the same targets.
TEST(ArmController, ATargetPastTheWristLimitDoesNotJumpTheArm) {
  for (const int restarts : {0, 4}) {
    ArmControllerConfig cc;
    cc.symmetric_gripper = false;  // a literal target: no half-turn folding
    cc.ik_restarts = restarts;
    Rig rig(250.0, cc);
    const Eigen::Isometry3d start = rig.controller->tcp_pose();
    std::vector<double> q = rig.robot->arm_positions();
    double worst = 0.0;      // largest change of one joint over one policy step (rad)
    double worst_tcp = 0.0;  // largest TCP displacement over one policy step (m)
    Eigen::Vector3d tcp = start.translation();
    for (int k = 1; k <= 70; ++k) {  // 0.1 rad a step: 7 rad, past joint 7's 5.8 rad range
      const Eigen::Matrix3d r =
          start.linear() * Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitZ());
      rig.controller->apply(make_action(start.translation(), r, 0.04));
      const std::vector<double> now = rig.robot->arm_positions();
      for (int j = 0; j < 7; ++j) worst = std::max(worst, std::fabs(now[j] - q[j]));
      q = now;
      const Eigen::Vector3d tcp_now = rig.controller->tcp_pose().translation();
      worst_tcp = std::max(worst_tcp, (tcp_now - tcp).norm());
      tcp = tcp_now;
    }
    if (restarts == 0) {
      EXPECT_LT(worst, 0.3);
      EXPECT_LT(worst_tcp, 0.03);
    } else {
      EXPECT_GT(worst, 1.0);
    }
  }
}

// Bullet's multibody (COM frames, principal axes) against core/robot_model's URDF-frame FK:
// two independent code paths must agree on every link pose.
TEST(RobotBody, LinkPosesMatchTheKinematicModel) {
  Rig rig;
  const RobotModel model = RobotModel::from_urdf_file(default_robot_urdf());
  RobotData data(model);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<double> q(7);
    for (int j = 0; j < 7; ++j) {
      std::uniform_real_distribution<double> u(rig.robot->arm_lower_limits()[j],
                                               rig.robot->arm_upper_limits()[j]);
      q[j] = u(rng);
    }
    rig.robot->reset_arm(q);
    std::vector<double> full(model.num_positions(), 0.0);
    for (int j = 0; j < 7; ++j) full[model.find_position(rig.robot->arm_joint_names()[j])] = q[j];
    full[model.find_position("panda_finger_joint1")] = rig.robot->finger_positions()[0];
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(-0.5, 0.0, 0.0);
    ASSERT_TRUE(forward_kinematics(model, base, full, data).ok());
    for (int l = 0; l < model.num_links(); ++l) {
      const Eigen::Isometry3d bullet = iso(rig.robot->link_pose(model.link_name(l)));
      const Eigen::Isometry3d& ref = data.link_world[l];
      EXPECT_LT((bullet.translation() - ref.translation()).norm(), 2e-5) << model.link_name(l);
      EXPECT_LT(Eigen::AngleAxisd(bullet.linear() * ref.linear().transpose()).angle(), 2e-5)
          << model.link_name(l);
    }
  }
}

// Targets over the tasks' workspace (top-down, with varied wrist yaw and some tilt); the
// simulated TCP (Bullet's state, not the IK's model) must settle within 2 mm / 1 degree.
TEST(RobotBody, ReachesIkTargetsAcrossTheWorkspace) {
  Rig rig;
  int checked = 0;
  double worst_mm = 0.0, worst_deg = 0.0;
  for (double x : {-0.2, 0.0, 0.15}) {
    for (double y : {-0.3, 0.0, 0.25}) {
      for (double z : {0.05, 0.3}) {
        const double yaw = 0.8 * x + 2.0 * y;  // a different wrist yaw per target
        const double tilt = z > 0.1 ? 0.3 : 0.0;
        const Eigen::Matrix3d r = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitX()))
                                      .toRotationMatrix();
        const Eigen::Vector3d p(x, y, z);
        // Go there in 10 steps, then hold for 1 s.
        const Eigen::Isometry3d start = rig.controller->last_target();
        for (int k = 1; k <= 20; ++k) {
          const double a = std::min(1.0, k / 10.0);
          const Eigen::Quaterniond q =
              Eigen::Quaterniond(start.linear()).slerp(a, Eigen::Quaterniond(r));
          rig.controller->apply(
              make_action((1 - a) * start.translation() + a * p, q.toRotationMatrix(), 0.04));
        }
        const Eigen::Isometry3d tcp = iso(rig.robot->link_pose("panda_tcp"));
        const double err_mm = 1e3 * (tcp.translation() - p).norm();
        const double err_deg =
            Eigen::AngleAxisd(tcp.linear() * r.transpose()).angle() * 180.0 / 3.14159265358979;
        EXPECT_LT(err_mm, 2.0) << x << " " << y << " " << z;
        EXPECT_LT(err_deg, 1.0) << x << " " << y << " " << z;
        worst_mm = std::max(worst_mm, err_mm);
        worst_deg = std::max(worst_deg, err_deg);
        const auto q_now = rig.robot->arm_positions();
        for (int j = 0; j < 7; ++j) {
          EXPECT_GE(q_now[j], rig.robot->arm_lower_limits()[j] - 1e-3);
          EXPECT_LE(q_now[j], rig.robot->arm_upper_limits()[j] + 1e-3);
        }
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 18);
  RecordProperty("worst_error_mm", std::to_string(worst_mm));
  RecordProperty("worst_error_deg", std::to_string(worst_deg));
}

TEST(RobotBody, JointLimitsHoldAgainstTargetsBeyondThem) {
  Rig rig;
  std::vector<double> q = kHome;
  q[3] = 0.5;   // joint 4 upper limit is -0.0698
  q[5] = -1.0;  // joint 6 lower limit is -0.0175
  rig.robot->set_arm_targets(q);
  rig.scene->step(500);
  const auto now = rig.robot->arm_positions();
  EXPECT_LE(now[3], -0.0698 + 1e-3);
  EXPECT_GE(now[5], -0.0175 - 1e-3);
  // Unreachable IK target (2 m away): the command stays within the limits.
  for (int k = 0; k < 10; ++k) {
    rig.controller->apply(
        make_action(Eigen::Vector3d(1.5, 0.0, 0.3), Eigen::Matrix3d::Identity(), 0.08));
  }
  const auto cmd = rig.controller->last_joint_target();
  const auto meas = rig.robot->arm_positions();
  for (int j = 0; j < 7; ++j) {
    EXPECT_GE(cmd[j], rig.robot->arm_lower_limits()[j]);
    EXPECT_LE(cmd[j], rig.robot->arm_upper_limits()[j]);
    EXPECT_GE(meas[j], rig.robot->arm_lower_limits()[j] - 1e-3);
    EXPECT_LE(meas[j], rig.robot->arm_upper_limits()[j] + 1e-3);
  }
  EXPECT_GT(rig.controller->ik_misses(), 0);
}

TEST(RobotBody, PdTracksAJointStepAndHoldsAgainstGravity) {
  Rig rig;
  std::vector<double> q = kHome;
  q[1] += 0.2;
  q[3] -= 0.15;
  rig.robot->set_arm_targets(q);
  rig.scene->step(250);  // 1 s
  const auto now = rig.robot->arm_positions();
  const auto vel = rig.robot->arm_velocities();
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(now[j], q[j], 1e-3) << j;
    EXPECT_NEAR(vel[j], 0.0, 1e-2) << j;
  }
  rig.robot->set_gripper_target(0.03);
  rig.scene->step(250);
  EXPECT_NEAR(rig.robot->gripper_width(), 0.03, 1e-3);
  EXPECT_NEAR(rig.robot->finger_positions()[0], rig.robot->finger_positions()[1], 1e-4);
}

TEST(RobotBody, SameSeedGivesABitIdenticalStateTrajectory) {
  auto run = [](std::uint64_t seed) {
    auto task = make_task("hang_mug");
    task->reset(seed);
    auto& hang = static_cast<HangMugTask&>(*task);
    HangMugOracle oracle(hang, 0);
    std::vector<double> trace;
    for (int k = 0; k < 60; ++k) {
      task->step(oracle.next_action());
      for (double v : task->robot().arm_positions()) trace.push_back(v);
      for (double v : task->robot().arm_velocities()) trace.push_back(v);
      const BodyPose p = task->scene().pose(hang.mug_id());
      trace.insert(trace.end(), p.position.begin(), p.position.end());
      trace.insert(trace.end(), p.orientation_xyzw.begin(), p.orientation_xyzw.end());
    }
    return trace;
  };
  const auto a = run(3), b = run(3), c = run(4);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  ASSERT_EQ(a.size(), c.size());
  EXPECT_NE(std::memcmp(a.data(), c.data(), a.size() * sizeof(double)), 0);
}

TEST(RobotBody, BadUrdfIsAClearInitError) {
  PhysicsSceneConfig sc;
  sc.world.step_hz = 250.0;
  PhysicsScene scene(sc);
  RobotBodyConfig rc;
  rc.urdf_path = "/nonexistent/robot.urdf";
  try {
    RobotBody r(scene.world(), rc);
    FAIL() << "no error";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.urdf"), std::string::npos);
  }
  const std::string bad =
      (std::filesystem::temp_directory_path() / "gendp_bad_robot.urdf").string();
  {
    std::ofstream f(bad);
    f << "<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/>";
  }
  rc.urdf_path = bad;
  try {
    RobotBody r(scene.world(), rc);
    FAIL() << "no error";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("malformed URDF"), std::string::npos) << e.what();
  }
  std::filesystem::remove(bad);
}

TEST(PhysicsScene, RejectsAStepRateTheControllerCannotDivide) {
  PhysicsSceneConfig sc;
  sc.world.step_hz = 240.0;  // 240 / 50 is not an integer
  EXPECT_THROW(PhysicsScene s(sc), InitError);
  sc.world.step_hz = 500.0;
  EXPECT_NO_THROW(PhysicsScene s(sc));
}

TEST(PhysicsScene, CompoundObjectRestsOnTheTableInItsObjectFrame) {
  PhysicsSceneConfig sc;
  sc.world.step_hz = 250.0;
  PhysicsScene scene(sc);
  // An L-shaped compound (two boxes) whose object frame is at its bottom corner: the COM is
  // elsewhere, but pose() reports the object frame.
  RigidSpec spec;
  ShapePiece a, b;
  a.size = {0.05, 0.01, 0.01};
  a.local.position = {0.05, 0.0, 0.01};
  b.size = {0.01, 0.01, 0.03};
  b.local.position = {0.0, 0.0, 0.03};
  spec.pieces = {a, b};
  spec.mass = 0.2;
  BodyPose p;
  p.position = {0.1, -0.05, 0.002};
  const ObjectId id = scene.add_object("ell", spec, p);
  scene.step(500);
  const BodyPose rest = scene.pose(id);
  EXPECT_NEAR(rest.position[0], 0.1, 2e-3);
  EXPECT_NEAR(rest.position[1], -0.05, 2e-3);
  EXPECT_NEAR(rest.position[2], 0.0, 2e-3);
  EXPECT_NEAR(std::fabs(rest.orientation_xyzw[3]), 1.0, 1e-3);
  EXPECT_THROW(scene.add_object("ell", spec, p), InitError);  // duplicate name
  RigidSpec empty;
  EXPECT_THROW(scene.add_object("none", empty, p), InitError);
  ShapePiece hull;
  hull.kind = ShapePiece::Kind::kConvexHull;
  hull.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  RigidSpec bad;
  bad.pieces = {hull};
  EXPECT_THROW(scene.add_object("flat", bad, p), InitError);
}

}  // namespace
}  // namespace gendp::sim
