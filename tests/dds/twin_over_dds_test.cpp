// Twin-in-the-loop over DDS is the in-process evaluation: `gendp deploy` runs as its own
// process (loopback, its own domain) against the twin node here, on the same seed as a
// sim::PolicyRollout (what `gendp eval` runs) of the same policy file. Lock step, the noise
// rule shared by both ((seed + episode) * 1009 + step) and the same pose round trip
// (core/arm_pose_command.h) make the two arms end in the same joint configuration. A
// random-weight policy of configs/insert_pencil.yaml's sizes (actions near a reachable pose,
// so every chunk passes the arm's checks), two episodes so the second starts after a jump of
// the instants.
#if defined(GENDP_DDS_TESTS_TWIN) && defined(GENDP_BIN)
#include <gtest/gtest.h>

#include <filesystem>

#include "core/init_error.h"
#include "platform/dds/twin/twin_node.h"
#include "platform/thread_pool.h"
#include "sim_bullet/policy_rollout.h"
#include "support/policy_bundle.h"
#include "tests/dds/deploy_process.h"

namespace gendp::dds {
namespace {

TEST(DdsTwinOverDds, DeployAgainstTheTwinNodeEndsWhereTheInProcessEvaluationEnds) {
  constexpr std::uint32_t kDomain = 133;
  constexpr std::uint64_t kSeed = 300;
  constexpr int kSteps = 20;
  const auto dir = std::filesystem::temp_directory_path() / "gendp_dds_twin_over_dds_test";
  const std::string weights = test::write_reachable_policy(dir, 9);
  const std::string log = (dir / "deploy.log").string();

  // In process, as gendp eval runs it.
  std::vector<std::vector<double>> expected;
  {
    tools::PolicyBundle bundle = tools::load_policy_bundle(weights, 1);
    const tools::TaskConfig& tc = bundle.task;
    tools::BackboneInstance backbone = tc.make_backbone();
    ThreadPool pool(1);
    sim::TaskConfig twin;
    twin.split = "train";
    twin.max_steps = kSteps;
    sim::PolicyRollout rollout(tc.task, twin, *bundle.model, tc.field.pipeline,
                               backbone.backbone.get(), tc.refs, pool, {});
    for (std::uint64_t s : {kSeed, kSeed + 1}) {
      rollout.record_video(false);
      rollout.run(s);
      const auto q = rollout.task().robot().arm_positions();
      expected.emplace_back(q.begin(), q.end());
    }
  }

  // Over DDS: deploy as its own process (forked before this process starts DDS threads).
  test::DeployProcess deploy(weights, kDomain, log,
                             {"--seed", std::to_string(kSeed), "--seconds", "300"});
  ASSERT_TRUE(deploy.started());
  DdsDomain domain(kDomain, loopback_config_xml());
  DdsParticipant twin_side(kDomain);
  TwinNodeConfig tc;
  tc.task = "insert_pencil";
  tc.split = "train";
  tc.max_steps = kSteps;
  tc.hold_timeout_s = 10.0;  // lock step without holds even on a loaded machine
  tc.first_chunk_timeout_s = 60.0;
  TwinNode twin(twin_side, tc);
  ASSERT_TRUE(twin.wait_for_subscriber(60.0)) << "deploy did not subscribe; see " << log;
  for (int e = 0; e < 2; ++e) {
    const TwinEpisodeResult r = twin.run_episode(kSeed + static_cast<std::uint64_t>(e), e);
    EXPECT_EQ(r.steps, kSteps);
    EXPECT_EQ(r.executed, kSteps) << "held " << r.held << "; see " << log;
    ASSERT_EQ(r.final_arm_positions.size(), expected[static_cast<std::size_t>(e)].size());
    for (std::size_t j = 0; j < r.final_arm_positions.size(); ++j) {
      EXPECT_EQ(r.final_arm_positions[j], expected[static_cast<std::size_t>(e)][j])
          << "episode " << e << " joint " << j << "; see " << log;
    }
  }
  // The policy moved the arm (so equal end points are not both the start).
  sim::TaskConfig still;
  still.split = "train";
  auto idle = sim::make_task("insert_pencil", still);
  idle->reset(kSeed);
  const auto q0 = idle->robot().arm_positions();
  double moved = 0.0;
  for (std::size_t j = 0; j < q0.size(); ++j)
    moved = std::max(moved, std::abs(q0[j] - expected[0][j]));
  EXPECT_GT(moved, 1e-3);
  if (!HasFailure()) std::filesystem::remove_all(dir);
}

// The eval / deploy loader's inference-time overrides: rows executed per chunk and keys of the
// embedded task config; weights that no longer match stop the load naming the tensor.
TEST(PolicyBundleOverrides, InferenceKeysChangeAndMismatchedWeightsAreInitErrors) {
  const auto dir = std::filesystem::temp_directory_path() / "gendp_policy_bundle_overrides";
  const std::string weights = test::write_reachable_policy(dir, 3);
  const tools::PolicyBundle plain = tools::load_policy_bundle(weights);
  EXPECT_EQ(plain.model->config().n_action_steps, 8);
  EXPECT_EQ(plain.model->config().diffusion.sampler, SamplerKind::kDdim);
  const tools::PolicyBundle b =
      tools::load_policy_bundle(weights, 1,
                                {"policy.n_action_steps=4", "policy.diffusion.sampler=ddpm",
                                 "policy.diffusion.num_inference_steps=100"});
  EXPECT_EQ(b.model->config().n_action_steps, 4);
  EXPECT_EQ(b.model->config().threads, 1);
  EXPECT_EQ(b.model->config().diffusion.sampler, SamplerKind::kDdpm);
  EXPECT_EQ(b.model->config().diffusion.num_inference_steps, 100);
  auto error_of = [&](const std::vector<std::string>& o) {
    try {
      tools::load_policy_bundle(weights, 0, o);
    } catch (const InitError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string too_many = error_of({"policy.n_action_steps=16"});
  EXPECT_NE(too_many.find("n_action_steps"), std::string::npos) << too_many;
  const std::string wrong = error_of({"policy.unet.down_dims=[32,64,128]"});
  EXPECT_NE(wrong.find(weights), std::string::npos) << wrong;
  EXPECT_NE(error_of({"policy.no_such_key=1"}), "");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gendp::dds
#endif
