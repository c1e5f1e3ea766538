// Killing the policy process mid-episode: `gendp deploy` runs as its own process (fork/exec,
// loopback, its own DDS domain) with a random-weight policy of configs/insert_pencil.yaml's
// sizes whose task config travels in the weight file (the bundle loader's path); the twin
// runs here as the arm side. Once the twin executes chunks, deploy gets SIGKILL; the twin
// arm must hold at its first check past the 200 ms watchdog, measured from the last valid
// chunk it received.
#if defined(GENDP_DDS_TESTS_TWIN) && defined(GENDP_BIN)
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "platform/dds/twin/twin_node.h"
#include "tests/dds/dds_test_support.h"
#include "tests/dds/deploy_process.h"

namespace gendp::dds {
namespace {

using test::steady_seconds;

TEST(DdsDeployProcess, KillingThePolicyProcessMidEpisodeMakesTheTwinArmHoldWithin200ms) {
  constexpr std::uint32_t kDomain = 132;
  const auto dir = std::filesystem::temp_directory_path() / "gendp_dds_kill_test";
  const std::string weights = test::write_reachable_policy(dir, 7);
  const std::string log = (dir / "deploy.log").string();
  test::DeployProcess deploy(weights, kDomain, log, {"--seconds", "120"});
  ASSERT_TRUE(deploy.started());
  const pid_t pid = deploy.pid();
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
  const int status = deploy.wait();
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
