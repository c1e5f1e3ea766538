// Closed-loop twin episodes with the static runtime (sim::PolicyRollout, behind gendp eval):
// the same (policy, seed) gives the same episode on every run and thread count, chunks are
// requested every n_action_steps, and a policy that does not fit the field is an init error.
#include "sim_bullet/policy_rollout.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include <Eigen/Geometry>

#include "core/init_error.h"
#include "platform/thread_pool.h"
#include "tests/support/policy_test_data.h"

namespace gendp::sim {
namespace {

namespace fs = std::filesystem;

ObservationPipelineConfig xyz_pipeline() {
  ObservationPipelineConfig p;
  p.field = without_semantics(pencil_field_config());
  p.field.workspace.min[2] = 0.003f;  // as configs/insert_pencil.yaml: the pencil lies below 1 cm
  p.gripper.num_points = p.field.num_gripper_points;
  return p;
}

PolicyConfig tiny_policy(int in_channels) {
  PolicyConfig c = test::tiny_policy_config(1000, in_channels, 32, 0.04f);
  c.diffusion.num_inference_steps = 4;
  return c;
}

struct Fixture {
  fs::path dir = fs::temp_directory_path() / ("gendp_policy_rollout_" + std::to_string(::getpid()));
  std::unique_ptr<const PolicyModel> model;
  Fixture(int in_channels = 3) {
    fs::create_directories(dir);
    const PolicyConfig c = tiny_policy(in_channels);
    model = PolicyModel::load(test::write_random_policy(c, (dir / "p.safetensors").string(), 5), c);
  }
  ~Fixture() { fs::remove_all(dir); }
};

TaskConfig short_task() {
  TaskConfig t;
  t.max_steps = 20;
  t.split = "test";
  return t;
}

TEST(PolicyRollout, SameSeedSameEpisodeOnAnyThreadCount) {
  Fixture f;
  SerialExecutor serial;
  PolicyRolloutOptions opt;
  opt.keep_first_field = true;
  PolicyRollout a("insert_pencil", short_task(), *f.model, xyz_pipeline(), nullptr, {}, serial,
                  opt);
  const PolicyEpisode e1 = a.run(7);
  const auto q1 = a.task().robot().arm_positions();
  const PolicyEpisode e2 = a.run(7);  // the same object again
  const auto q2 = a.task().robot().arm_positions();
  ThreadPool pool(2);
  PolicyRollout b("insert_pencil", short_task(), *f.model, xyz_pipeline(), nullptr, {}, pool, opt);
  const PolicyEpisode e3 = b.run(7);
  const auto q3 = b.task().robot().arm_positions();

  EXPECT_EQ(e1.steps, 20);
  EXPECT_EQ(e1.chunks, 3);  // steps 0, 8, 16 (n_action_steps 8)
  EXPECT_EQ(e1.failed_steps, 0) << e1.first_error;
  EXPECT_EQ(e1.times.field.size(), 5u);  // frames 0, 7, 8, 15, 16
  ASSERT_FALSE(e1.first_field.empty());
  // The episode reports what reset drew (eval.json's failure analysis reads it).
  EXPECT_EQ(e1.object_xy, a.task().randomization().object_xy);
  EXPECT_EQ(e1.object_yaw, a.task().randomization().object_yaw);
  // A random policy does not lift the pencil in 20 steps.
  EXPECT_FALSE(e1.success);
  EXPECT_EQ(e1.first_success_step, -1);
  // The trace has one row per step; its object column is the pencil (on the table, still).
  ASSERT_EQ(e1.trace.size(), 20u);
  EXPECT_NEAR(e1.trace.front()[4], e1.object_xy[0], 0.02);
  EXPECT_NEAR(e1.trace.front()[5], e1.object_xy[1], 0.02);
  // ... and its orientation columns the pencil's drawn yaw about the vertical (w >= 0).
  const auto& r0 = e1.trace.front();
  const Eigen::Quaterniond drawn(Eigen::AngleAxisd(e1.object_yaw, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond traced(r0[11], r0[8], r0[9], r0[10]);
  EXPECT_NEAR(traced.norm(), 1.0, 1e-4);
  EXPECT_GE(r0[11], 0.0f);
  EXPECT_LT(traced.angularDistance(drawn), 0.05);
  EXPECT_EQ(e1.trace.back()[7], 0.0f);
  for (const PolicyEpisode* e : {&e2, &e3}) {
    EXPECT_EQ(e->steps, e1.steps);
    EXPECT_EQ(e->success, e1.success);
    EXPECT_EQ(e->instance, e1.instance);
    EXPECT_EQ(e->object_yaw, e1.object_yaw);
    EXPECT_EQ(e->trace, e1.trace);
    EXPECT_EQ(e->first_field, e1.first_field);
  }
  EXPECT_EQ(q1, q2);
  EXPECT_EQ(q1, q3);
  // A different seed is a different episode.
  const PolicyEpisode other = a.run(8);
  EXPECT_NE(other.first_field, e1.first_field);
}

TEST(PolicyRollout, PolicyThatDoesNotFitTheFieldIsAnInitError) {
  Fixture f(4);  // xyz + 1 semantic channel, but the field is xyz only
  SerialExecutor serial;
  try {
    PolicyRollout r("insert_pencil", short_task(), *f.model, xyz_pipeline(), nullptr, {}, serial);
    FAIL() << "expected an InitError";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("4 x 1000"), std::string::npos) << e.what();
  }
}

// The takeover's grasp mode (gendp collect --takeover-policy --grasp-mode) is checked against
// the task's oracle when the rollout is built, not when the oracle first takes the arm.
TEST(PolicyRollout, TakeoverGraspModeTheOracleLacksIsAnInitError) {
  Fixture f;
  SerialExecutor serial;
  PolicyRolloutOptions opt;
  opt.takeover_grasp_mode = 3;
  try {
    PolicyRollout r("insert_pencil", short_task(), *f.model, xyz_pipeline(), nullptr, {}, serial,
                    opt);
    FAIL() << "expected an InitError";
  } catch (const InitError& e) {
    EXPECT_NE(
        std::string(e.what()).find("takeover grasp mode 3: insert_pencil's oracle has modes 0-2"),
        std::string::npos)
        << e.what();
  }
  opt.takeover_grasp_mode = 2;
  EXPECT_NO_THROW(PolicyRollout("insert_pencil", short_task(), *f.model, xyz_pipeline(), nullptr,
                                {}, serial, opt));
}

}  // namespace
}  // namespace gendp::sim
