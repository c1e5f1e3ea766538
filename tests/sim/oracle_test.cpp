#include <gtest/gtest.h>

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <initializer_list>
#include <string>
#include <utility>

#include "core/init_error.h"
#include "sim_bullet/oracle_hang_mug.h"
#include "sim_bullet/oracle_insert_pencil.h"
#include "sim_bullet/task_hang_mug.h"
#include "sim_bullet/task_insert_pencil.h"
#include "sim_bullet/task_oracle.h"

namespace gendp::sim {
namespace {

// Runs one oracle episode; checks the grasp-assist rule on every step: it may only engage
// while both fingers touch the object, and it must be off whenever the commanded opening is
// wider than when it engaged.
template <typename TaskT, typename OracleT>
bool run_episode(TaskT& task, std::uint64_t seed, const std::string& split_instance,
                 int* engaged_steps, ObjectId object) {
  task.reset(seed, split_instance);
  OracleT oracle(task, static_cast<int>(seed % OracleT::kNumGraspModes));
  bool was_engaged = false, released = false;
  double width_at_engage = 0.0;
  while (!task.done() && !oracle.finished()) {
    const Action10 a = oracle.next_action();
    task.step(a);
    const bool engaged = task.robot().grasp_engaged();
    // The oracles grasp once: after the release, fingers backing off the object must not
    // glue it to the hand again.
    EXPECT_FALSE(released && engaged) << "seed " << seed << " step " << task.steps_taken()
                                      << ": grasp re-engaged with the gripper open";
    released = released || (was_engaged && !engaged);
    if (engaged && !was_engaged) {
      EXPECT_TRUE(task.robot().fingers_touch(task.scene().rigid_body(object), 2e-3))
          << "seed " << seed << " step " << task.steps_taken();
      width_at_engage = a[9];
    }
    if (engaged) {
      ++*engaged_steps;
      EXPECT_LE(a[9], width_at_engage + 1e-3) << "grasp kept while the gripper opened";
    }
    was_engaged = engaged;
  }
  EXPECT_TRUE(oracle.finished()) << "seed " << seed << " ran out of steps";
  return task.success();
}

TEST(Oracle, HangMugSucceedsOnTrainAndTestInstances) {
  TaskConfig train_cfg;
  HangMugTask train(train_cfg);
  TaskConfig test_cfg;
  test_cfg.split = "test";
  HangMugTask test(test_cfg);
  int ok = 0, engaged = 0, runs = 0;
  for (std::uint64_t seed = 100; seed < 104; ++seed) {
    train.reset(seed);
    ok += run_episode<HangMugTask, HangMugOracle>(train, seed, "", &engaged, train.mug_id());
    test.reset(seed);
    ok += run_episode<HangMugTask, HangMugOracle>(test, seed, "", &engaged, test.mug_id());
    runs += 2;
  }
  EXPECT_GE(ok, runs - 1) << ok << "/" << runs;
  EXPECT_GT(engaged, 0);
  RecordProperty("hang_mug_success", std::to_string(ok) + "/" + std::to_string(runs));
}

TEST(Oracle, InsertPencilSucceedsOnTrainAndTestInstances) {
  TaskConfig train_cfg;
  InsertPencilTask train(train_cfg);
  TaskConfig test_cfg;
  test_cfg.split = "test";
  InsertPencilTask test(test_cfg);
  int ok = 0, engaged = 0, runs = 0;
  for (std::uint64_t seed = 100; seed < 104; ++seed) {
    train.reset(seed);
    ok += run_episode<InsertPencilTask, InsertPencilOracle>(train, seed, "", &engaged,
                                                            train.pencil_id());
    test.reset(seed);
    ok += run_episode<InsertPencilTask, InsertPencilOracle>(test, seed, "", &engaged,
                                                            test.pencil_id());
    runs += 2;
  }
  EXPECT_GE(ok, runs - 1) << ok << "/" << runs;
  EXPECT_GT(engaged, 0);
  RecordProperty("insert_pencil_success", std::to_string(ok) + "/" + std::to_string(runs));
}

// Oracle revision 3 plans its grasp and its turn into the hole to keep the wrist (joint 7)
// kWristMarginRad off its limits. On these train seeds revision 2 ran joint 7 to 2.898 of its
// 2.8973 rad (1, 4, 19, 26) or to -2.897 (39): policies trained on that, a little off, drove
// the arm against the limit, where twin revision 4 stalls it.
TEST(Oracle, InsertPencilKeepsTheWristOffItsLimits) {
  TaskConfig cfg;
  InsertPencilTask task(cfg);
  for (const std::uint64_t seed : {1, 4, 19, 26, 39}) {
    task.reset(seed);
    const double lower = task.robot().arm_lower_limits()[6];
    const double upper = task.robot().arm_upper_limits()[6];
    InsertPencilOracle oracle(task, static_cast<int>(seed % InsertPencilOracle::kNumGraspModes));
    double room = upper - lower;
    while (!task.done() && !oracle.finished()) {
      task.step(oracle.next_action());
      const double q7 = task.robot().arm_positions()[6];
      room = std::min({room, q7 - lower, upper - q7});
    }
    EXPECT_TRUE(task.success()) << "seed " << seed;
    EXPECT_EQ(task.controller().ik_misses(), 0) << "seed " << seed;
    // The plan's margin less the arm's tracking lag.
    EXPECT_GT(room, InsertPencilOracle::kWristMarginRad - 0.05) << "seed " << seed;
  }
}

// The fixture is the train tree on both splits (the paper's protocol). Regression: on these
// test-mug seeds the open fingers backing off the rim were pushed apart, the grasp assist
// took that for a grasp and carried the hung mug away (1006 ended held at 0.26 m).
TEST(Oracle, HangMugReleaseStaysReleasedOnTestMugs) {
  TaskConfig cfg;
  cfg.split = "test";
  ASSERT_EQ(cfg.fixture, "train");
  HangMugTask task(cfg);
  int engaged = 0;
  for (const std::uint64_t seed : {1006ull, 1073ull}) {
    task.reset(seed);  // the mug's id exists once a scene is built
    EXPECT_TRUE((run_episode<HangMugTask, HangMugOracle>(task, seed, "", &engaged, task.mug_id())))
        << "seed " << seed;
  }
  EXPECT_GT(engaged, 0);
}

// The takeover the eval's diagnosis and the recovery demonstrations use: an oracle built
// after the mug is already held and lifted (here by another oracle) reads the grasp mode off
// the hand, carries on from the measured state and hangs the mug.
TEST(Oracle, HangMugTakeOverHoldingHangsTheHeldMug) {
  TaskConfig cfg;
  HangMugTask task(cfg);
  for (const std::uint64_t seed : {100ull, 101ull, 102ull}) {
    task.reset(seed);
    const double z0 = task.mug_pose().translation().z();
    HangMugOracle first(task, static_cast<int>(seed % HangMugOracle::kNumGraspModes));
    while (!task.done() &&
           !(task.robot().grasp_engaged() && task.mug_pose().translation().z() > z0 + 0.05)) {
      task.step(first.next_action());
    }
    ASSERT_FALSE(task.done()) << "seed " << seed << ": the first oracle never lifted the mug";
    const int mode = HangMugOracle::grasp_mode_in_hand(task);
    EXPECT_EQ(mode, static_cast<int>(seed % HangMugOracle::kNumGraspModes)) << "seed " << seed;
    HangMugOracle second(task, mode);
    second.take_over_holding();
    EXPECT_STREQ(second.phase_name(), "above_pre_hang");
    const int taken = task.steps_taken();
    while (!task.done() && !second.finished()) task.step(second.next_action());
    EXPECT_TRUE(second.finished()) << "seed " << seed;
    EXPECT_GT(task.steps_taken(), taken + 20);
    EXPECT_TRUE(task.success()) << "seed " << seed;
  }
}

// A takeover before the grasp: from the approach (far from the mug) the new oracle goes through
// the pre-grasp pose; from the descent (above its rim point) it descends straight onto it, with
// the grasp mode read off the TCP's place over the rim. Both hang the mug, the first after it
// was moved away from where the first oracle planned its grasp.
TEST(Oracle, HangMugTakeOverGraspingGraspsAndHangs) {
  // The mug poses these seeds were written for: the full circle of yaws. (In the default window
  // seeds 102 and 104 fail their descent takeover: the twin throws the hung mug off, and a hang
  // 11 cm from the holder.)
  TaskConfig cfg;
  cfg.object_yaw = "full";
  HangMugTask task(cfg);
  for (const std::uint64_t seed : {100ull, 101ull, 102ull}) {
    for (const bool in_descent : {false, true}) {
      task.reset(seed);
      const int mode = static_cast<int>(seed % HangMugOracle::kNumGraspModes);
      HangMugOracle first(task, mode);
      int steps = 0;
      if (in_descent) {
        while (!task.done() && std::string(first.phase_name()) != "descend")
          task.step(first.next_action());
        for (int i = 0; i < 3; ++i) task.step(first.next_action());
      } else {
        for (; steps < 4; ++steps) task.step(first.next_action());
        // As if the policy had nudged the mug: 3 cm and 0.3 rad off where the first oracle
        // planned its grasp; the new oracle plans on the mug where it stands.
        Eigen::Isometry3d moved = task.mug_pose();
        moved.translation() += Eigen::Vector3d(0.03, -0.02, 0.0);
        moved.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * moved.linear();
        task.scene().set_pose(task.mug_id(), to_body_pose(moved));
      }
      ASSERT_FALSE(task.robot().grasp_engaged()) << "seed " << seed;
      const int in_hand = HangMugOracle::grasp_mode_in_hand(task);
      if (in_descent) {
        EXPECT_EQ(in_hand, mode) << "seed " << seed;
      }
      HangMugOracle second(task, in_hand);
      second.take_over_grasping();
      EXPECT_STREQ(second.phase_name(), in_descent ? "descend" : "pre_grasp") << "seed " << seed;
      while (!task.done() && !second.finished()) task.step(second.next_action());
      EXPECT_TRUE(second.finished()) << "seed " << seed << " descent " << in_descent;
      EXPECT_TRUE(task.success()) << "seed " << seed << " descent " << in_descent;
    }
  }
}

// A takeover in a fixed grasp mode (recovery data for a policy trained on one mode's
// demonstrations): the hand is above mode 1's rim point, yet the oracle re-grasps in mode 0,
// as those demonstrations do, and hangs the mug; read off the hand (-1) it takes mode 1.
TEST(Oracle, HangMugTakeOverInAFixedGraspMode) {
  TaskConfig cfg;
  HangMugTask task(cfg);
  for (const int mode : {-1, 0}) {
    task.reset(100);
    HangMugOracle first(task, 1);
    while (!task.done() && std::string(first.phase_name()) != "descend")
      task.step(first.next_action());
    ASSERT_EQ(HangMugOracle::grasp_mode_in_hand(task), 1);
    TaskOracle second = TaskOracle::take_over(task, 0.0, mode);
    ASSERT_TRUE(second.hang);
    EXPECT_EQ(second.hang->grasp_mode(), mode < 0 ? 1 : 0);
    // Mode 1's rim point is not above mode 0's: the fixed-mode oracle goes round via the
    // pre-grasp pose, the other descends straight on.
    EXPECT_STREQ(second.phase_name(), mode < 0 ? "descend" : "pre_grasp");
    while (!task.done() && !second.finished()) task.step(second.next());
    EXPECT_TRUE(task.success()) << "mode " << mode;
  }
  try {
    TaskOracle::take_over(task, 0.0, 3);
    FAIL() << "expected an InitError";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("grasp mode 3: hang_mug's oracle has modes 0-2"),
              std::string::npos)
        << e.what();
  }
}

TEST(Oracle, AboveGraspIsTheCylinderAboveTheGraspPoint) {
  Eigen::Isometry3d grasp = Eigen::Isometry3d::Identity();
  grasp.translation() = Eigen::Vector3d(0.3, -0.1, 0.05);
  auto at = [&](double dx, double dy, double dz) {
    Eigen::Isometry3d t = grasp;
    t.translation() += Eigen::Vector3d(dx, dy, dz);
    return above_grasp(t, grasp);
  };
  EXPECT_TRUE(at(0, 0, 0));
  EXPECT_TRUE(at(0.01, -0.01, 0.09));
  EXPECT_FALSE(at(0.012, 0.012, 0.05));  // 17 mm to the side
  EXPECT_FALSE(at(0, 0, 0.11));          // higher than a descent
  EXPECT_FALSE(at(0, 0, -0.01));         // below the grasp
}

// The TCP pose at which the Insert Pencil oracle (grasp mode 1) starts to close on seed's pencil;
// false if the episode ends before it does. The task is left at that step.
bool oracle_grasp_pose(InsertPencilTask& task, std::uint64_t seed, Eigen::Isometry3d* grasp) {
  task.reset(seed);
  InsertPencilOracle oracle(task, 1);
  while (!task.done() && std::string(oracle.phase_name()) != "close")
    task.step(oracle.next_action());
  *grasp = task.controller().tcp_pose();
  return std::string(oracle.phase_name()) == "close";
}

// The grasp assist glues an object to the hand only when the finger pads squeeze it. Both
// fingertips resting on the pencil's top while the hand closes touch it, and the assist used to
// take that for a grasp: the bundled policy "lifted" pencils so, hanging under its fingertips
// (the pencil's centre 13-15 mm below the TCP at widths from 0 to 28 mm), a hold no real
// gripper has. Here the hand is turned a quarter turn from the oracle's grasp, so the closing
// axis runs along the pencil and the open fingertips come down on its top; closing then slides
// them along it. Nothing may be gripped, and the pencil stays on the table.
TEST(GraspAssist, FingertipsOnThePencilsTopDoNotLiftIt) {
  TaskConfig cfg;
  InsertPencilTask task(cfg);
  for (const std::uint64_t seed : {100ull, 101ull, 102ull}) {
    Eigen::Isometry3d grasp;
    ASSERT_TRUE(oracle_grasp_pose(task, seed, &grasp)) << "seed " << seed;
    const Eigen::Matrix3d along =
        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() * grasp.linear();
    const double radius = task.pencil().pencil->radius;

    task.reset(seed);
    const double z0 = task.pencil_pose().translation().z();
    const btRigidBody* pencil = task.scene().rigid_body(task.pencil_id());
    // Over the pencil's middle, so that the two fingertips press on it evenly; fingertips (9 mm
    // beyond the TCP) 1 cm above its top.
    Eigen::Vector3d at = task.pencil_pose().translation();
    at.z() = z0 + radius + 0.009 + 0.01;
    const auto go = [&](const Eigen::Vector3d& to, double width, int steps) {
      for (int i = 0; i < steps && !task.done(); ++i) task.step(make_action(to, along, width));
    };
    go(at + Eigen::Vector3d(0, 0, 0.15), 0.03, 30);  // turn the hand high above the pencil
    go(at + Eigen::Vector3d(0, 0, 0.04), 0.03, 20);
    go(at, 0.03, 10);
    for (int i = 0; i < 20 && !task.robot().fingers_touch(pencil, 1e-3); ++i) {
      at.z() -= 0.001;
      go(at, 0.03, 1);
    }
    ASSERT_TRUE(task.robot().fingers_touch(pencil, 1e-3))
        << "seed " << seed << ": both fingertips should rest on the pencil";
    EXPECT_FALSE(task.robot().fingers_squeeze(pencil)) << "seed " << seed;
    go(at, 0.02, 5);
    EXPECT_FALSE(task.robot().grasp_engaged()) << "seed " << seed;
    go(at + Eigen::Vector3d(0, 0, 0.10), 0.02, 20);
    EXPECT_LT(task.pencil_pose().translation().z(), z0 + 0.01) << "seed " << seed;
  }
}

// The grasp errors behind results/experiments/insert_pencil_wide_open/: the oracle's approach
// (pre-grasp 10 cm above, its speeds) aimed 15 mm to either side of its grasp, across the
// pencil's axis, as about half the policies' first grasps came down. Up to twin revision 4 a
// fingertip of oracle revision 1's 3 cm opening landed on the pencil and nothing was lifted (on
// seeds 101, 102, 104; not on 100): the fingertip pressed the pencil into the table and the
// contact's velocity correction threw it aside. From revision 5 (split impulse, 500 Hz) the
// fingertip's edge rolls it in and the 3 cm opening catches it too, held centred at its
// thickness. Revision 2's 7 cm (InsertPencilOracle::kOpenWidth) catches it either way. Without
// the aligning pads (twin revision 2) a hand turned 30 degrees from the pencil's axis closes on
// it askew: the grasp assist holds it at ~2 cm (the oracle's grasps: ~6 mm), the carried pose of
// the 7 cm experiment's failed episodes (23 - 34 mm); a squeeze 15 mm off can also leave it a
// few mm off centre and a little askew (seed 102: 4.5 mm, held at 13 mm), which the aligning
// rule (the next test) corrects.
// The oracle's grasp of `seed` (oracle_grasp_pose) turned by `yaw` about the vertical and moved
// `across` along the closing direction, approached from 10 cm above at the oracle's speeds with
// the fingers open to `width`, closed and lifted back. Returns whether the pencil was lifted
// 5 cm; *held_width: the opening it is held at.
bool try_pencil_grasp(InsertPencilTask& task, std::uint64_t seed, const Eigen::Isometry3d& grasp,
                      double across, double yaw, double width, double* held_width) {
  const double dt = 1.0 / kPolicyHz;
  task.reset(seed);
  const Eigen::Vector3d p0 = task.pencil_pose().translation();
  Eigen::Isometry3d at = grasp;
  at.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * grasp.linear();
  at.translation() += grasp.linear().col(1) * across;  // the fingers close along TCP y
  Eigen::Isometry3d above = at;
  above.translation().z() += 0.10;
  MotionGenerator m;
  m.reset(task.controller().tcp_pose(), task.robot().gripper_width());
  m.set_gripper(width);
  for (int i = 0; i < 80 && !m.step_towards(above, 0.3, 1.5, dt); ++i) task.step(m.action());
  for (int i = 0; i < 40 && !m.step_towards(at, 0.08, 1.0, dt); ++i) task.step(m.action());
  for (int i = 0; i < 3; ++i) task.step(m.action());
  m.set_gripper(0.0);
  for (int i = 0; i < 10; ++i) task.step(m.action());
  for (int i = 0; i < 30 && !m.step_towards(above, 0.12, 1.0, dt); ++i) task.step(m.action());
  *held_width = task.robot().gripper_width();
  return task.pencil_pose().translation().z() > p0.z() + 0.05;
}

// The pencil's axis in the world.
Eigen::Vector3d pencil_axis(InsertPencilTask& task) {
  const Vec3& tip = task.pencil().pencil->tip_axis;
  return task.pencil_pose().linear() * Eigen::Vector3d(tip[0], tip[1], tip[2]);
}

TEST(Oracle, InsertPencilOpeningAgainstGraspErrors) {
  TaskConfig cfg;
  cfg.grasp_assist_aligns = false;
  InsertPencilTask task(cfg);
  constexpr double kNarrow = 0.03, kWide = InsertPencilOracle::kOpenWidth;
  static_assert(kWide == 0.07);
  for (const std::uint64_t seed : {101ull, 102ull, 104ull}) {
    Eigen::Isometry3d grasp;
    ASSERT_TRUE(oracle_grasp_pose(task, seed, &grasp)) << "seed " << seed;
    const auto try_grasp = [&](double across, double yaw, double width, double* held_width) {
      return try_pencil_grasp(task, seed, grasp, across, yaw, width, held_width);
    };
    double held = 0.0;
    for (const double across : {-0.015, 0.015}) {
      const std::string at_case =
          "seed " + std::to_string(seed) + " across " + std::to_string(across);
      // Centred between the fingers: the TCP's distance from the pencil's axis along the
      // closing direction (the roll can also turn the pencil a little, moving its centre).
      const auto off_centre = [&] {
        const Eigen::Isometry3d tcp = task.controller().tcp_pose();
        const Eigen::Vector3d axis = pencil_axis(task);
        Eigen::Vector3d v = tcp.translation() - task.pencil_pose().translation();
        v -= v.dot(axis) * axis;
        return std::fabs(v.dot(tcp.linear().col(1)));
      };
      ASSERT_TRUE(try_grasp(across, 0.0, kNarrow, &held)) << at_case << " opening 3 cm";
      EXPECT_LT(held, 0.010) << at_case << " opening 3 cm";
      EXPECT_LT(off_centre(), 0.003) << at_case << " opening 3 cm";
      ASSERT_TRUE(try_grasp(across, 0.0, kWide, &held)) << at_case << " opening 7 cm";
      // Not the failed episodes' carried pose (23 - 34 mm).
      EXPECT_LT(held, 0.015) << at_case << " opening 7 cm";
      EXPECT_LT(off_centre(), 0.006) << at_case << " opening 7 cm";
    }
    ASSERT_TRUE(try_grasp(0.0, 0.0, kNarrow, &held)) << "seed " << seed;
    EXPECT_LT(held, 0.010) << "seed " << seed;
    ASSERT_TRUE(try_grasp(0.0, M_PI / 6, kWide, &held)) << "seed " << seed << " turned 30 deg";
    EXPECT_GT(held, 0.012) << "seed " << seed << ": the pencil should be held askew";
  }
}

// TaskConfig::grasp_assist_aligns (on from twin revision 3): the hand turned 20-40 degrees from
// the pencil (and up to 15 mm off its axis) closes on it with the fingers 7 cm open; the assist
// holds the pencil square to the closing axis, as flat pads leave it, at the pencil's own
// thickness, and centred between the fingers. Without the rule such grasps hold it askew (the
// test above).
TEST(GraspAssist, AlignedSqueezeHoldsAPencilSquareBetweenThePads) {
  TaskConfig cfg;
  ASSERT_TRUE(cfg.grasp_assist_aligns) << "twin revision 3's default";
  InsertPencilTask task(cfg);
  constexpr double kWide = InsertPencilOracle::kOpenWidth;
  for (const std::uint64_t seed : {100ull, 101ull, 102ull}) {
    Eigen::Isometry3d grasp;
    ASSERT_TRUE(oracle_grasp_pose(task, seed, &grasp)) << "seed " << seed;
    const double diameter = 2.0 * task.pencil().pencil->radius;
    // (yaw degrees, metres across): off the axis by 15 mm and turned 40 degrees a fingertip can
    // land on the pencil (seed 102), a miss and not this rule's case. On seed 102 turned 20
    // degrees and 15 mm off, the pads close on the sharpened cone from twin revision 5 (5.9 mm
    // apart, the body is 7.0 mm): the width guard's case, held as it lies (the next test).
    for (const auto& [yaw_deg, across] : std::initializer_list<std::pair<double, double>>{
             {-40, 0}, {20, 0}, {30, 0}, {40, 0}, {-30, 0.015}, {20, 0.015}, {30, 0.015}}) {
      const std::string at_case = "seed " + std::to_string(seed) + " yaw " +
                                  std::to_string(yaw_deg) + " across " + std::to_string(across);
      if (seed == 102 && yaw_deg == 20 && across > 0) {
        double held = 0.0;
        ASSERT_TRUE(try_pencil_grasp(task, seed, grasp, across, yaw_deg * M_PI / 180, kWide, &held))
            << at_case;
        EXPECT_LT(held, diameter - 0.0005) << at_case << ": the pads on the cone";
        continue;
      }
      double held = 0.0;
      ASSERT_TRUE(try_pencil_grasp(task, seed, grasp, across, yaw_deg * M_PI / 180, kWide, &held))
          << at_case;
      EXPECT_TRUE(task.robot().grasp_engaged()) << at_case;
      EXPECT_LT(held, diameter + 0.003) << at_case;
      const Eigen::Isometry3d tcp = task.controller().tcp_pose();
      const Eigen::Vector3d axis = pencil_axis(task);
      // square to the closing axis (TCP y) within 3 degrees
      EXPECT_LT(std::fabs(axis.dot(tcp.linear().col(1))), std::sin(3.0 * M_PI / 180)) << at_case;
      Eigen::Vector3d v = tcp.translation() - task.pencil_pose().translation();
      v -= v.dot(axis) * axis;
      EXPECT_LT(std::fabs(v.dot(tcp.linear().col(1))), 0.003) << at_case;
    }
  }
}

// The rule's width guard: fingers already closer than the squared pencil's width squeeze something
// narrower than its body, here its sharpened tip (the pads over the cone, the TCP 3 mm from the
// graphite point, the hand square to the pencil). Squaring the pencil there would put its body
// inside both fingers (a first version of the rule did; Bullet then threw the arm apart); it is
// held as it lies, exactly as without the rule.
TEST(GraspAssist, AlignedSqueezeHoldsATipGraspAsItLies) {
  TaskConfig with_rule, without_rule;
  without_rule.grasp_assist_aligns = false;
  InsertPencilTask on(with_rule), off(without_rule);
  for (const std::uint64_t seed : {100ull, 101ull, 102ull}) {
    Eigen::Isometry3d grasp;
    ASSERT_TRUE(oracle_grasp_pose(on, seed, &grasp)) << "seed " << seed;
    on.reset(seed);
    const Vec3& tip_local = on.pencil().pencil->tip_point;
    const Eigen::Vector3d tip =
        on.pencil_pose() * Eigen::Vector3d(tip_local[0], tip_local[1], tip_local[2]);
    const Eigen::Vector3d axis = pencil_axis(on);
    Eigen::Isometry3d at_tip = grasp;
    at_tip.translation() += axis * (axis.dot(tip - grasp.translation()) - 0.003);
    const double diameter = 2.0 * on.pencil().pencil->radius;
    double held_on = 0.0, held_off = 0.0;
    try_pencil_grasp(on, seed, at_tip, 0.0, 0.0, InsertPencilOracle::kOpenWidth, &held_on);
    try_pencil_grasp(off, seed, at_tip, 0.0, 0.0, InsertPencilOracle::kOpenWidth, &held_off);
    ASSERT_TRUE(on.robot().grasp_engaged()) << "seed " << seed << ": the tip was not gripped";
    EXPECT_LT(held_on, diameter - 0.001) << "seed " << seed << ": not the guard's case";
    EXPECT_EQ(held_on, held_off) << "seed " << seed;
    EXPECT_TRUE(on.pencil_pose().matrix() == off.pencil_pose().matrix())
        << "seed " << seed << "\n"
        << on.pencil_pose().matrix() << "\n"
        << off.pencil_pose().matrix();
  }
}

// The rule leaves bodies that are not long alone: a Hang Mug oracle episode with it runs
// exactly as without it (the mug's final pose bit for bit), and hangs the mug.
TEST(GraspAssist, AlignedSqueezeLeavesAMugAsItIs) {
  const auto final_pose = [](bool aligns, bool* success) {
    TaskConfig cfg;
    cfg.grasp_assist_aligns = aligns;
    HangMugTask task(cfg);
    task.reset(100);
    int engaged = 0;
    *success = run_episode<HangMugTask, HangMugOracle>(task, 100, "", &engaged, task.mug_id());
    EXPECT_GT(engaged, 0);
    return task.mug_pose();
  };
  bool with = false, without = false;
  const Eigen::Isometry3d a = final_pose(true, &with), b = final_pose(false, &without);
  EXPECT_TRUE(with);
  EXPECT_TRUE(without);
  EXPECT_TRUE(a.matrix() == b.matrix()) << a.matrix() << "\n" << b.matrix();
}

// Insert Pencil's takeovers: with the pencil lifted in the hand (the mode read off where the
// TCP holds it), and before the grasp with the pencil moved off where the first oracle planned.
TEST(Oracle, InsertPencilTakeOverHoldingAndGrasping) {
  TaskConfig cfg;
  InsertPencilTask task(cfg);
  for (const std::uint64_t seed : {100ull, 101ull, 102ull}) {
    for (const bool holding : {true, false}) {
      task.reset(seed);
      const double z0 = task.pencil_pose().translation().z();
      const int mode = static_cast<int>(seed % InsertPencilOracle::kNumGraspModes);
      InsertPencilOracle first(task, mode);
      if (holding) {
        while (!task.done() && !(task.robot().grasp_engaged() &&
                                 task.pencil_pose().translation().z() > z0 + 0.05)) {
          task.step(first.next_action());
        }
        ASSERT_TRUE(task.robot().grasp_engaged()) << "seed " << seed;
        EXPECT_EQ(InsertPencilOracle::grasp_mode_in_hand(task), mode) << "seed " << seed;
      } else {
        for (int i = 0; i < 4; ++i) task.step(first.next_action());
        Eigen::Isometry3d moved = task.pencil_pose();
        moved.translation() += Eigen::Vector3d(-0.02, 0.02, 0.0);
        moved.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * moved.linear();
        task.scene().set_pose(task.pencil_id(), to_body_pose(moved));
      }
      InsertPencilOracle second(task, InsertPencilOracle::grasp_mode_in_hand(task));
      if (holding) {
        second.take_over_holding();
        EXPECT_STREQ(second.phase_name(), "above_pre_insert");
      } else {
        second.take_over_grasping();
        EXPECT_STREQ(second.phase_name(), "pre_grasp");
      }
      while (!task.done() && !second.finished()) task.step(second.next_action());
      EXPECT_TRUE(second.finished()) << "seed " << seed << " holding " << holding;
      EXPECT_TRUE(task.success()) << "seed " << seed << " holding " << holding;
    }
  }
}

// Without a grasp (gripper kept open) the oracle's motions must not accidentally "succeed":
// the success test is not trivially true.
TEST(Oracle, HangMugFailsWhenTheGripperNeverCloses) {
  TaskConfig cfg;
  HangMugTask task(cfg);
  task.reset(101);
  HangMugOracle oracle(task, 0);
  while (!task.done() && !oracle.finished()) {
    Action10 a = oracle.next_action();
    a[9] = 0.08;
    task.step(a);
  }
  EXPECT_FALSE(task.robot().grasp_engaged());
  EXPECT_FALSE(task.success());
}

}  // namespace
}  // namespace gendp::sim
