#include "sim_bullet/task.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "core/init_error.h"
#include "sim_bullet/task_hang_mug.h"
#include "sim_bullet/task_insert_pencil.h"

namespace gendp::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(TaskSuccess, HangMugCriterionOnConstructedStates) {
  const Eigen::Vector3d holder(0.05, 0.22, 0.0);
  EXPECT_TRUE(hang_mug_success({0.05, 0.22, 0.2}, holder));
  EXPECT_TRUE(hang_mug_success({0.05 + 0.099, 0.22, 0.101}, holder));
  EXPECT_FALSE(hang_mug_success({0.05, 0.22, 0.1}, holder));  // height must exceed 0.1
  EXPECT_FALSE(hang_mug_success({0.05, 0.22, 0.3}, holder));  // and stay below 0.3
  EXPECT_FALSE(hang_mug_success({0.05, 0.22, 0.0}, holder));  // on the table
  EXPECT_FALSE(hang_mug_success({0.05 + 0.061, 0.22 + 0.08, 0.2}, holder));  // dxy > 0.1
  EXPECT_TRUE(hang_mug_success({0.05 + 0.06, 0.22 + 0.079, 0.2}, holder));
  // Only the xy distance counts: the holder's own height does not matter.
  EXPECT_TRUE(hang_mug_success({0.05, 0.22, 0.2}, {0.05, 0.22, 5.0}));
}

TEST(TaskSuccess, InsertPencilCriterionOnConstructedStates) {
  const Eigen::Vector3d hole(-1.0, 0.0, 0.0);
  EXPECT_TRUE(insert_pencil_success({0, 0, 0.07}, {1, 0, 0}, hole));
  EXPECT_TRUE(insert_pencil_success({0, 0, 0.07}, {-1, 0, 0}, hole));  // either direction
  EXPECT_FALSE(insert_pencil_success({0, 0, 0.05}, {1, 0, 0}, hole));  // height > 0.05
  // |cos| = 0.8 exactly is not enough; 0.81 is.
  EXPECT_FALSE(insert_pencil_success({0, 0, 0.07}, {0.8, 0.6, 0.0}, hole));
  EXPECT_TRUE(insert_pencil_success({0, 0, 0.07}, {0.81, std::sqrt(1 - 0.81 * 0.81), 0}, hole));
  // The angle is measured in the xy-plane: a steep pencil with an aligned projection passes.
  EXPECT_TRUE(insert_pencil_success({0, 0, 0.07}, {0.2, 0.01, 0.98}, hole));
  EXPECT_FALSE(insert_pencil_success({0, 0, 0.07}, {0, 1, 0}, hole));
  EXPECT_FALSE(insert_pencil_success({0, 0, 0.07}, {0, 0, 1}, hole));  // no xy direction
}

TEST(Task, UnknownTaskOrInstanceIsAClearError) {
  try {
    make_task("stack_cups");
    FAIL();
  } catch (const InitError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("stack_cups"), std::string::npos);
    EXPECT_NE(m.find("hang_mug, insert_pencil"), std::string::npos) << m;
  }
  auto task = make_task("hang_mug");
  try {
    task->reset(0, "pencil_train_00");
    FAIL();
  } catch (const InitError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown instance 'pencil_train_00'"), std::string::npos) << m;
    EXPECT_NE(m.find("mug_train_00"), std::string::npos) << m;
  }
  TaskConfig bad;
  bad.physics_hz = 260.0;
  EXPECT_THROW(make_task("insert_pencil", bad), InitError);
  bad = {};
  bad.split = "validation";
  EXPECT_THROW(make_task("hang_mug", bad), InitError);
  bad = {};
  bad.fixture = "unseen";
  try {
    make_task("hang_mug", bad);
    ADD_FAILURE() << "a bad fixture was accepted";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("fixture"), std::string::npos) << e.what();
  }
}

// The paper's protocol: one fixed mug tree / sharpener, whatever the instance split; the
// held-out fixture only when asked for.
TEST(Task, FixtureIsTheTrainOneUnlessAskedOtherwise) {
  for (const char* split : {"train", "test"}) {
    for (const char* fixture : {"train", "test"}) {
      TaskConfig cfg;
      cfg.split = split;
      if (std::string(fixture) == "test") cfg.fixture = fixture;
      HangMugTask mug(cfg);
      mug.reset(7);
      EXPECT_EQ(mug.tree().id, std::string("mug_tree_") + fixture + "_00") << split;
      EXPECT_EQ(mug.randomization().instance.rfind(std::string("mug_") + split + "_", 0), 0u);
      InsertPencilTask pencil(cfg);
      pencil.reset(7);
      EXPECT_EQ(pencil.sharpener().id, std::string("sharpener_") + fixture + "_00") << split;
    }
  }
}

// The randomisation draws exactly what the documentation promises.
void check_ranges(const std::string& name, const TaskConfig& cfg = {}) {
  auto task = make_task(name, cfg);
  const YawRange yaw = task->yaw_range();
  const SpawnArea area = task->spawn_area();
  EXPECT_GE(area.x_max - area.x_min, 0.2);
  EXPECT_GE(area.y_max - area.y_min, 0.2);
  double x_lo = 1, x_hi = -1, y_lo = 1, y_hi = -1;
  int quadrant[4] = {0, 0, 0, 0};
  std::set<std::string> seen;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    // Randomisation without building physics: reset builds it, so sample a subset fully.
    task->reset(seed);
    const TaskRandomization& r = task->randomization();
    EXPECT_EQ(r.seed, seed);
    EXPECT_GE(r.object_xy[0], area.x_min);
    EXPECT_LT(r.object_xy[0], area.x_max);
    EXPECT_GE(r.object_xy[1], area.y_min);
    EXPECT_LT(r.object_xy[1], area.y_max);
    EXPECT_GE(r.object_yaw, -kPi);
    EXPECT_LT(r.object_yaw, kPi);
    // Inside the task's yaw range (which may cross +-pi), drawn over all of it.
    const double from_min = std::fmod(r.object_yaw - yaw.min + 4 * kPi, 2 * kPi);
    EXPECT_LT(from_min, yaw.max - yaw.min + 1e-12) << name << " seed " << seed;
    x_lo = std::min(x_lo, r.object_xy[0]);
    x_hi = std::max(x_hi, r.object_xy[0]);
    y_lo = std::min(y_lo, r.object_xy[1]);
    y_hi = std::max(y_hi, r.object_xy[1]);
    ++quadrant[static_cast<int>(std::floor(from_min / ((yaw.max - yaw.min) / 4))) % 4];
    seen.insert(r.instance);
    EXPECT_GE(r.render.light_intensity, 0.8);
    EXPECT_LE(r.render.light_intensity, 1.2);
    for (double c : r.render.colour_scale) {
      EXPECT_GE(c, 0.9);
      EXPECT_LE(c, 1.1);
    }
    EXPECT_LT(r.render.light_direction[2], 0.0);  // light from above
    // The drawn object pose is what the scene holds (object frame, on the table).
    const Eigen::Vector3d p =
        to_isometry(task->scene().pose(task->scene().find(name == "hang_mug" ? "mug" : "pencil")))
            .translation();
    EXPECT_NEAR(p.x(), r.object_xy[0], 1e-6);
    EXPECT_NEAR(p.y(), r.object_xy[1], 1e-6);
    const Eigen::Matrix3d rot =
        to_isometry(task->scene().pose(task->scene().find(name == "hang_mug" ? "mug" : "pencil")))
            .linear();
    const double scene_yaw = std::atan2(rot(1, 0), rot(0, 0));
    EXPECT_NEAR(std::remainder(scene_yaw - r.object_yaw, 2 * kPi), 0.0, 1e-6);
  }
  EXPECT_GT(x_hi - x_lo, 0.9 * (area.x_max - area.x_min));
  EXPECT_GT(y_hi - y_lo, 0.9 * (area.y_max - area.y_min));
  for (int q = 0; q < 4; ++q) EXPECT_GT(quadrant[q], 40) << name << " yaw quadrant " << q;
  const auto ids = task->instances("train");
  EXPECT_EQ(seen, std::set<std::string>(ids.begin(), ids.end())) << name;
}

TEST(Task, HangMugRandomisationRanges) {
  check_ranges("hang_mug");
  TaskConfig full;
  full.object_yaw = "full";
  check_ranges("hang_mug", full);
}
TEST(Task, InsertPencilRandomisationRanges) {
  check_ranges("insert_pencil");
}

// Hang Mug's default yaw is the authors' 90-degree window, the handle (+x in the mug frame)
// towards the robot's base (-x) +-45 degrees; "full" is the whole circle. Only the yaw's range
// differs: the same seed draws the same instance, position and lighting either way, and Insert
// Pencil's default is the full circle, bit for bit the draw it always was.
TEST(Task, HangMugYawWindowFacesTheRobotAndKeepsTheOtherDraws) {
  TaskConfig full;
  full.object_yaw = "full";
  auto window = make_task("hang_mug"), circle = make_task("hang_mug", full);
  EXPECT_NEAR(window->yaw_range().min, 0.75 * kPi, 1e-12);
  EXPECT_NEAR(window->yaw_range().max, 1.25 * kPi, 1e-12);
  EXPECT_FALSE(window->yaw_range().full_circle());
  EXPECT_TRUE(circle->yaw_range().full_circle());
  EXPECT_EQ(window->yaw_range().text(), "[135, 225) deg");
  int outside_window = 0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    window->reset(seed);
    circle->reset(seed);
    const TaskRandomization &w = window->randomization(), &c = circle->randomization();
    EXPECT_EQ(w.instance, c.instance);
    EXPECT_EQ(w.object_xy, c.object_xy);
    EXPECT_EQ(w.render.light_direction, c.render.light_direction);
    EXPECT_EQ(w.render.colour_scale, c.render.colour_scale);
    const Eigen::Vector3d handle =
        dynamic_cast<HangMugTask&>(*window).mug_pose().linear() * Eigen::Vector3d::UnitX();
    // The handle points within 45 degrees of -x, the way the robot's base (at x = -0.5) faces.
    EXPECT_LT(handle.x(), -std::cos(kPi / 4) + 1e-9) << seed;
    EXPECT_LT(window->robot_base().position[0], -0.4);
    outside_window += std::cos(c.object_yaw - kPi) < std::cos(kPi / 4);
  }
  EXPECT_GT(outside_window, 15);  // the full circle draws yaws the window never does
  TaskConfig pencil_full;
  pencil_full.object_yaw = "full";
  auto pencil = make_task("insert_pencil"), pencil_circle = make_task("insert_pencil", pencil_full);
  for (std::uint64_t seed : {0u, 5u, 200017u}) {
    pencil->reset(seed);
    pencil_circle->reset(seed);
    EXPECT_EQ(pencil->randomization().object_yaw, pencil_circle->randomization().object_yaw);
  }
  TaskConfig bad;
  bad.object_yaw = "half";
  try {
    make_task("hang_mug", bad);
    ADD_FAILURE() << "a bad object_yaw was accepted";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("object_yaw"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("half"), std::string::npos) << e.what();
  }
}

TEST(Task, ResetIsDeterministicAndTestSplitUsesTestInstances) {
  TaskConfig cfg;
  cfg.split = "test";
  auto a = make_task("hang_mug", cfg), b = make_task("hang_mug", cfg);
  a->reset(42);
  b->reset(42);
  EXPECT_EQ(a->randomization().instance, b->randomization().instance);
  EXPECT_EQ(a->randomization().object_xy, b->randomization().object_xy);
  EXPECT_EQ(a->randomization().object_yaw, b->randomization().object_yaw);
  EXPECT_EQ(a->randomization().instance.rfind("mug_test_", 0), 0u);
  const auto train = a->instances("train"), test = a->instances("test");
  for (const auto& id : test) {
    EXPECT_EQ(std::find(train.begin(), train.end(), id), train.end()) << id;
  }
}

TEST(Task, SuccessReadsThePhysicsState) {
  auto task = make_task("hang_mug");
  task->reset(1);
  auto& hang = static_cast<HangMugTask&>(*task);
  EXPECT_FALSE(task->success());  // on the table
  BodyPose p;
  p.position = {hang.holder_position().x() + 0.03, hang.holder_position().y() - 0.05, 0.18};
  task->scene().set_pose(hang.mug_id(), p);
  EXPECT_TRUE(task->success());
  p.position[2] = 0.35;
  task->scene().set_pose(hang.mug_id(), p);
  EXPECT_FALSE(task->success());

  auto pencil_task = make_task("insert_pencil");
  pencil_task->reset(1);
  auto& ins = static_cast<InsertPencilTask&>(*pencil_task);
  EXPECT_FALSE(pencil_task->success());
  const double yaw = std::atan2(ins.hole_axis_world().y(), ins.hole_axis_world().x());
  BodyPose q;
  q.position = {0.0, 0.15, 0.07};
  q.orientation_xyzw = {0.0, 0.0, std::sin(yaw / 2), std::cos(yaw / 2)};
  pencil_task->scene().set_pose(ins.pencil_id(), q);
  EXPECT_TRUE(pencil_task->success());
  const double across = yaw + kPi / 2;
  q.orientation_xyzw = {0.0, 0.0, std::sin(across / 2), std::cos(across / 2)};
  pencil_task->scene().set_pose(ins.pencil_id(), q);
  EXPECT_FALSE(pencil_task->success());
}

TEST(Task, StepStopsAtMaxSteps) {
  TaskConfig cfg;
  cfg.max_steps = 3;
  auto task = make_task("insert_pencil", cfg);
  task->reset(0);
  const Eigen::Isometry3d t = task->controller().tcp_pose();
  const Action10 hold = make_action(t.translation(), t.linear(), 0.08);
  EXPECT_TRUE(task->step(hold));
  EXPECT_TRUE(task->step(hold));
  EXPECT_TRUE(task->step(hold));
  EXPECT_TRUE(task->done());
  EXPECT_FALSE(task->step(hold));
  EXPECT_EQ(task->steps_taken(), 3);
  EXPECT_NEAR(task->scene().world().time_s(), 0.3, 1e-9);
}

}  // namespace
}  // namespace gendp::sim
