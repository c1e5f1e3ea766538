// Killing the policy process mid-episode: `gendp deploy` runs as its own process (fork/exec,
// loopback, its own DDS domain) with a random-weight policy of configs/insert_pencil.yaml's
// sizes whose task config travels in the weight file (the bundle loader's path); the twin
// runs here as the arm side. Once the twin executes chunks, deploy gets SIGKILL; the twin
// arm must hold at its first check past the 200 ms watchdog, measured from the last valid
// chunk it received.
#if defined(GENDP_DDS_TESTS_TWIN) && defined(GENDP_BIN)
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "core/policy_weights.h"
#include "platform/dds/twin/twin_node.h"
#include "support/task_config.h"
#include "tests/dds/dds_test_support.h"
#include "tests/support/policy_test_data.h"
#include "tests/support/robot_test_assets.h"

namespace gendp::dds {
namespace {

using test::steady_seconds;

// Actions near a reachable TCP pose pointing down (x, y, z, rotation columns 0 and 1,
// gripper), so the random policy's chunks pass the arm's checks and are executed.
MinMaxNormalizer reachable_actions() {
  const std::vector<float> lo = {0.40f,  -0.05f, 0.25f, 0.99f,  -0.01f,
                                 -0.01f, -0.01f, -1.0f, -0.01f, 0.01f};
  const std::vector<float> hi = {0.45f, 0.05f, 0.30f,  1.0f,  0.01f,
                                 0.01f, 0.01f, -0.99f, 0.01f, 0.03f};
  return MinMaxNormalizer(lo, hi);
}

TEST(DdsDeployProcess, KillingThePolicyProcessMidEpisodeMakesTheTwinArmHoldWithin200ms) {
  constexpr std::uint32_t kDomain = 132;
  const std::string root = ::gendp::test::repo_root();
  const tools::TaskConfig task =
      tools::load_task_config(root + "/configs/insert_pencil.yaml",
                              {"robot.urdf=" + root + "/assets/robots/panda/panda.urdf",
                               "refs=" + root + "/configs/refs/insert_pencil_twin_parts.npy"});
  PolicyConfig pc = task.policy;
  pc.threads = 1;
  const auto dir = std::filesystem::temp_directory_path() / "gendp_dds_kill_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string weights = (dir / "policy.safetensors").string();
  write_policy_weights(weights, pc, reachable_actions(),
                       ::gendp::test::random_policy_tensors(pc, 7), task.policy_metadata());
  const std::string log = (dir / "deploy.log").string();

  // Fork before this process starts any DDS thread; the child only execs (argv prepared).
  const std::string domain_arg = std::to_string(kDomain);
  const char* argv[] = {
      GENDP_BIN,    "deploy",    "--policy", weights.c_str(), "--domain", domain_arg.c_str(),
      "--loopback", "--threads", "1",        "--wait",        "60",       "--seconds",
      "120",        nullptr};
  const int log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ASSERT_GE(log_fd, 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // Relative paths of a stored config resolve from the checkout.
    if (chdir(root.c_str()) != 0 || dup2(log_fd, STDOUT_FILENO) < 0 ||
        dup2(log_fd, STDERR_FILENO) < 0)
      _exit(126);
    execv(GENDP_BIN, const_cast<char* const*>(argv));
    _exit(127);
  }
  close(log_fd);
  struct KillOnExit {  // no orphan deploy when an assertion ends the test early
    pid_t pid;
    ~KillOnExit() {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, WNOHANG);
    }
  } guard{pid};
  DdsDomain domain(kDomain, loopback_config_xml());
  DdsParticipant twin_side(kDomain);
  TwinNodeConfig tc;
  tc.task = "insert_pencil";
  tc.max_steps = 12;
  tc.first_chunk_timeout_s = 5.0;  // a lost instant costs one held step, not the test
  TwinNode twin(twin_side, tc);

  ASSERT_TRUE(twin.wait_for_subscriber(60.0)) << "deploy did not subscribe; see " << log;

  std::atomic<bool> stop{false};
  std::atomic<bool> killed{false};
  std::int64_t chunks_at_kill = 0;
  std::thread killer([&] {
    // Kill once the twin has taken 3 valid chunks (deploy runs the policy step by then); end
    // the episode if that never happens.
    const double end = steady_seconds() + 90.0;
    while (twin.chunks_received() < 3 && steady_seconds() < end && !stop.load())
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    chunks_at_kill = twin.chunks_received();
    kill(pid, SIGKILL);
    killed = true;
    if (chunks_at_kill < 3) stop = true;
  });
  const TwinEpisodeResult r = twin.run_episode(0, 0, &stop);
  stop = true;
  killer.join();
  int status = 0;
  waitpid(pid, &status, 0);
  std::printf(
      "chunks before kill %lld; twin: %d steps, executed %lld, held %lld, watchdog holds %lld, "
      "hold latency %.1f ms; chunks %s\n",
      static_cast<long long>(chunks_at_kill), r.steps, static_cast<long long>(r.executed),
      static_cast<long long>(r.held), static_cast<long long>(r.watchdog_holds),
      1e3 * r.max_hold_latency_s, r.chunk_counts.c_str());
  ASSERT_TRUE(killed.load());
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "see " << log;
  EXPECT_GE(chunks_at_kill, 3) << "deploy published too few chunks; see " << log;
  EXPECT_GE(r.executed, 2);
  // After the kill the arm holds: at least once by the watchdog, and every step after it.
  EXPECT_GE(r.watchdog_holds, 1);
  EXPECT_GE(r.held, 1);
  // Measured from the last valid chunk: the watchdog's 200 ms plus at most one 50 Hz control
  // period of checking (the twin checks every 5 ms while it waits).
  EXPECT_GT(r.max_hold_latency_s, 0.2);
  EXPECT_LE(r.max_hold_latency_s, 0.2 + 0.02);
  if (!HasFailure()) std::filesystem::remove_all(dir);  // else keep deploy.log
}

}  // namespace
}  // namespace gendp::dds
#endif
