// Twin-in-the-loop over DDS is the in-process evaluation: `gendp deploy` runs as its own
// process (loopback, its own domain) against the twin node here, on the same seed as a
// sim::PolicyRollout (what `gendp eval` runs) of the same policy file. Lock step, the noise
// rule shared by both ((seed + episode) * 1009 + step) and the same pose round trip
// (core/arm_pose_command.h) make the two arms end in the same joint configuration. A
// random-weight policy of configs/insert_pencil.yaml's sizes (actions near a reachable pose,
// so every chunk passes the arm's checks), two episodes so the second starts after a jump of
// the instants.
#if defined(GENDP_DDS_TESTS_TWIN) && defined(GENDP_BIN)
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "core/init_error.h"
#include "core/policy_weights.h"
#include "platform/dds/twin/twin_node.h"
#include "platform/thread_pool.h"
#include "sim_bullet/policy_rollout.h"
#include "support/policy_bundle.h"
#include "support/task_config.h"
#include "tests/support/policy_test_data.h"
#include "tests/support/robot_test_assets.h"

namespace gendp::dds {
namespace {

MinMaxNormalizer reachable_actions() {
  const std::vector<float> lo = {0.40f,  -0.05f, 0.25f, 0.99f,  -0.01f,
                                 -0.01f, -0.01f, -1.0f, -0.01f, 0.01f};
  const std::vector<float> hi = {0.45f, 0.05f, 0.30f,  1.0f,  0.01f,
                                 0.01f, 0.01f, -0.99f, 0.01f, 0.03f};
  return MinMaxNormalizer(lo, hi);
}

TEST(DdsTwinOverDds, DeployAgainstTheTwinNodeEndsWhereTheInProcessEvaluationEnds) {
  constexpr std::uint32_t kDomain = 133;
  constexpr std::uint64_t kSeed = 300;
  constexpr int kSteps = 20;
  const std::string root = ::gendp::test::repo_root();
  const tools::TaskConfig task =
      tools::load_task_config(root + "/configs/insert_pencil.yaml",
                              {"robot.urdf=" + root + "/assets/robots/panda/panda.urdf",
                               "refs=" + root + "/configs/refs/insert_pencil_twin_parts.npy"});
  PolicyConfig pc = task.policy;
  pc.threads = 1;
  const auto dir = std::filesystem::temp_directory_path() / "gendp_dds_twin_over_dds_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string weights = (dir / "policy.safetensors").string();
  write_policy_weights(weights, pc, reachable_actions(),
                       ::gendp::test::random_policy_tensors(pc, 9), task.policy_metadata());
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
  const std::string domain_arg = std::to_string(kDomain), seed_arg = std::to_string(kSeed);
  const char* argv[] = {
      GENDP_BIN,    "deploy",    "--policy", weights.c_str(), "--domain",       domain_arg.c_str(),
      "--loopback", "--threads", "1",        "--seed",        seed_arg.c_str(), "--wait",
      "60",         "--seconds", "300",      nullptr};
  const int log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ASSERT_GE(log_fd, 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (chdir(root.c_str()) != 0 || dup2(log_fd, STDOUT_FILENO) < 0 ||
        dup2(log_fd, STDERR_FILENO) < 0)
      _exit(126);
    execv(GENDP_BIN, const_cast<char* const*>(argv));
    _exit(127);
  }
  close(log_fd);
  struct KillOnExit {
    pid_t pid;
    ~KillOnExit() {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  } guard{pid};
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
  const std::string root = ::gendp::test::repo_root();
  const tools::TaskConfig task =
      tools::load_task_config(root + "/configs/insert_pencil.yaml",
                              {"robot.urdf=" + root + "/assets/robots/panda/panda.urdf",
                               "refs=" + root + "/configs/refs/insert_pencil_twin_parts.npy"});
  const auto dir = std::filesystem::temp_directory_path() / "gendp_policy_bundle_overrides";
  std::filesystem::create_directories(dir);
  const std::string weights = (dir / "policy.safetensors").string();
  write_policy_weights(weights, task.policy, reachable_actions(),
                       ::gendp::test::random_policy_tensors(task.policy, 3),
                       task.policy_metadata());
  const tools::PolicyBundle plain = tools::load_policy_bundle(weights);
  EXPECT_EQ(plain.model->config().n_action_steps, 8);
  EXPECT_EQ(plain.model->config().diffusion.sampler, SamplerKind::kDdim);
  const tools::PolicyBundle b = tools::load_policy_bundle(
      weights, 1, 4, {"policy.diffusion.sampler=ddpm", "policy.diffusion.num_inference_steps=100"});
  EXPECT_EQ(b.model->config().n_action_steps, 4);
  EXPECT_EQ(b.model->config().threads, 1);
  EXPECT_EQ(b.model->config().diffusion.sampler, SamplerKind::kDdpm);
  EXPECT_EQ(b.model->config().diffusion.num_inference_steps, 100);
  auto error_of = [&](int action_steps, const std::vector<std::string>& o) {
    try {
      tools::load_policy_bundle(weights, 0, action_steps, o);
    } catch (const InitError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of(16, {}).find("n_action_steps"), std::string::npos) << error_of(16, {});
  const std::string wrong = error_of(0, {"policy.unet.down_dims=[32,64,128]"});
  EXPECT_NE(wrong.find(weights), std::string::npos) << wrong;
  EXPECT_NE(error_of(0, {"policy.no_such_key=1"}), "");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gendp::dds
#endif
