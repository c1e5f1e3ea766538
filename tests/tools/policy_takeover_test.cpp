// The oracle takeover of sim::PolicyRollout (eval --oracle-takeover, collect --takeover-policy)
// with the committed policies driving until the takeover: the recorded demonstration is
// the episode from the takeover on, in the authors' layout, continuous with what the policy
// did before it, and a file that reads back the same.
#include <gtest/gtest.h>

#if GENDP_HAVE_BULLET
#include <unistd.h>
#include <filesystem>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "platform/episode_file.h"
#include "platform/thread_pool.h"
#include "sim_bullet/policy_rollout.h"
#include "support/policy_bundle.h"
#include "tests/support/robot_test_assets.h"

namespace gendp::tools {
namespace {

std::vector<std::string> paths(const std::string& task) {
  return {"robot.urdf=" + test::panda_urdf_path(),
          "refs=" + test::repo_root() + "/configs/refs/" + task + "_twin_parts.npy"};
}

struct Rollout {
  PolicyBundle bundle;
  BackboneInstance backbone;
  ThreadPool pool{2};
  std::unique_ptr<sim::PolicyRollout> rollout;
  Rollout(const std::string& task, const sim::PolicyRolloutOptions& opt,
          int max_steps = sim::kMaxPolicySteps)
      : bundle(load_policy_bundle(test::repo_root() + "/policies/" + task + ".safetensors", 2,
                                  paths(task))) {
    backbone = bundle.task.make_backbone();
    sim::TaskConfig twin;
    twin.robot_urdf = bundle.task.field.robot.urdf;
    twin.max_steps = max_steps;
    rollout =
        std::make_unique<sim::PolicyRollout>(task, twin, *bundle.model, bundle.task.field.pipeline,
                                             backbone.backbone.get(), bundle.task.refs, pool, opt);
  }
};

TEST(PolicyTakeover, RecordsTheOracleFromTheTakeoverOn) {
  // A seed on which the bundled policy lifts the mug (the file of 2026-12-24, the mug's yaw in
  // the task's window; it lifted the mug on all 50 seen table seeds).
  constexpr std::uint64_t kLiftingSeed = 100002;
  sim::PolicyRolloutOptions opt;
  opt.oracle_takeover = 10;
  opt.record_takeover = true;
  Rollout r("hang_mug", opt);
  const sim::PolicyEpisode ep = r.rollout->run(kLiftingSeed);
  ASSERT_GE(ep.takeover_step, 10) << "the policy never lifted the mug on this seed";
  const Episode& d = ep.demo;
  d.validate("takeover demo");
  // The recording ends where the oracle is done, and holds every step from the takeover on.
  EXPECT_EQ(d.frames, ep.steps - ep.takeover_step);
  EXPECT_LT(ep.steps, 400);
  EXPECT_EQ(d.views.size(), 4u);
  // Its first frame is the state the policy left: the TCP and width traced after the step
  // before the takeover, the mug lifted in the hand.
  const auto& before = ep.trace[static_cast<std::size_t>(ep.takeover_step - 1)];
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(d.ee_pos[c], before[c], 1e-4) << c;
  EXPECT_NEAR(d.joint_pos[7], before[3], 1e-4);
  EXPECT_GT(before[6], ep.trace.front()[6] + sim::kTakeoverRiseM);
  // The oracle keeps squeezing while it carries: its first commands close the gripper.
  EXPECT_EQ(d.cartesian_action[6], 0.0);
  EXPECT_TRUE(ep.success);

  const auto dir =
      std::filesystem::temp_directory_path() / ("gendp_takeover_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = episode_path(dir.string(), kLiftingSeed);
  write_episode(path, d);
  const Episode back = read_episode(path);
  EXPECT_EQ(back.frames, d.frames);
  EXPECT_EQ(back.cartesian_action, d.cartesian_action);
  EXPECT_EQ(back.view(d.views[0].name)->depth, d.views[0].depth);
  std::filesystem::remove_all(dir);

  // Without recording the same takeover happens at the same step and the episode runs to the
  // end (the criterion on the final state).
  sim::PolicyRolloutOptions plain = opt;
  plain.record_takeover = false;
  Rollout q("hang_mug", plain);
  const sim::PolicyEpisode e2 = q.rollout->run(kLiftingSeed);
  EXPECT_EQ(e2.takeover_step, ep.takeover_step);
  EXPECT_EQ(e2.steps, 400);
  EXPECT_EQ(e2.demo.frames, 0);
  EXPECT_TRUE(e2.success);
  EXPECT_FALSE(e2.held_at_end) << "the oracle let go of the mug on the branch";
}

// PolicyEpisode::held_at_end (eval.json's successes_held_at_end): an episode cut short while the
// policy carries the mug ends with it in the hand.
TEST(PolicyTakeover, HeldAtEndSaysTheHandStillHoldsTheObject) {
  Rollout r("hang_mug", {}, 60);
  const sim::PolicyEpisode ep = r.rollout->run(100002);
  ASSERT_EQ(ep.steps, 60);
  ASSERT_GT(ep.trace.back()[6], ep.trace.front()[6] + 0.05) << "not carried at step 60";
  EXPECT_TRUE(ep.held_at_end);
}

// A takeover at a fixed step before the policy's grasp: the oracle grasps the mug afresh where
// it stands (recovery labels for the approach), its first command the open approach width.
TEST(PolicyTakeover, AtAStepBeforeTheGraspTheOracleGraspsAfresh) {
  sim::PolicyRolloutOptions opt;
  opt.oracle_takeover_at_step = 12;
  opt.record_takeover = true;
  Rollout r("hang_mug", opt);
  const sim::PolicyEpisode ep = r.rollout->run(300001);
  ASSERT_EQ(ep.takeover_step, 12);
  const Episode& d = ep.demo;
  d.validate("takeover demo");
  EXPECT_EQ(d.frames, ep.steps - 12);
  const auto& before = ep.trace[11];
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(d.ee_pos[c], before[c], 1e-4) << c;
  // The mug still stands where reset put it (the policy had not reached it).
  EXPECT_NEAR(before[6], ep.trace.front()[6], 2e-3);
  EXPECT_NEAR(d.cartesian_action[6], 0.045, 1e-6);
  EXPECT_TRUE(ep.success);

  // The two kinds of takeover exclude each other.
  EXPECT_THROW(r.rollout->set_oracle_takeover(0), InitError);
  r.rollout->set_oracle_takeover_at_step(-1);
  r.rollout->set_oracle_takeover(0);
  EXPECT_THROW(r.rollout->set_oracle_takeover_at_step(5), InitError);
}

// Insert Pencil's takeover after the lift: the recorded episode starts with the pencil in the
// hand and the oracle inserts it.
TEST(PolicyTakeover, InsertPencilHasOneToo) {
  sim::PolicyRolloutOptions opt;
  opt.oracle_takeover = 0;
  opt.record_takeover = true;
  Rollout r("insert_pencil", opt);
  // Seed 300002, not 300001: on 300001 the policy's grasp leaves the pencil turned so that
  // the oracle's insertion needs joint 7 past its limit. Twin revision 3 got there through an
  // IK restart that threw the arm 0.2 - 0.34 m a step; on revision 4 the wrist stalls at the
  // limit (1760 IK misses) and the pencil never reaches the hole.
  const sim::PolicyEpisode ep = r.rollout->run(300002);
  ASSERT_GE(ep.takeover_step, 1) << "the policy never lifted the pencil on this seed";
  EXPECT_EQ(ep.ik_misses, 0);
  ep.demo.validate("takeover demo");
  EXPECT_EQ(ep.demo.frames, ep.steps - ep.takeover_step);
  const auto& before = ep.trace[static_cast<std::size_t>(ep.takeover_step - 1)];
  // The rise is counted from the pencil's height at reset; the trace's first row is after the
  // first step, when the pencil may have settled a little (the previous bundled policy on twin
  // revision 3: the takeover came 49.2 mm above that row, 50 mm above the reset height).
  EXPECT_GT(before[6], ep.trace.front()[6] + sim::kTakeoverRiseM - 0.0015);
  EXPECT_TRUE(ep.success);
}

}  // namespace
}  // namespace gendp::tools
#endif
