// gendp twin-node --task hang_mug --seed S [--episodes N] [--split test] [--domain D]
//                 [--loopback] [--hold-ms 200] [--max-steps N] [--no-labels] [--camera-rig R]
// The Bullet twin as the robot over Cyclone DDS (platform/dds/twin/twin_node.h): per 10 Hz
// step it publishes the 4 camera streams, joint states and TCP pose, waits (lock step, within
// the arm's watchdog) for a chunk from `gendp deploy`, and executes the due step through the
// twin's 50 Hz controller or holds. Prints each episode's success and the bridge's counts.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "core/init_error.h"
#include "platform/dds/dds_participant.h"
#include "platform/dds/twin/twin_node.h"

namespace gendp::tools {
namespace {

struct TwinNodeArgs {
  dds::TwinNodeConfig node;
  std::uint64_t seed = 0;
  int episodes = 1;
  std::uint32_t domain = 0;
  bool loopback = false, no_labels = false;
  double hold_ms = 200.0, connect_s = 60.0;
};

void run_twin_node(TwinNodeArgs a) {
  if (a.episodes < 1) throw InitError("--episodes must be >= 1");
  a.node.labels = !a.no_labels;
  a.node.hold_timeout_s = 1e-3 * a.hold_ms;
  std::unique_ptr<dds::DdsDomain> domain;
  if (a.loopback) domain = std::make_unique<dds::DdsDomain>(a.domain, dds::loopback_config_xml());
  dds::DdsParticipant p(a.domain);
  dds::TwinNode node(p, a.node);
  std::printf(
      "twin-node: %s (%s split, camera rig %s) on DDS domain %u; waiting for gendp deploy\n",
      a.node.task.c_str(), a.node.split.c_str(), a.node.camera_rig.c_str(), a.domain);
  std::fflush(stdout);
  if (!node.wait_for_subscriber(a.connect_s)) {
    throw InitError("twin-node: no subscriber of " + std::string(dds::kJointStatesTopic) +
                    " within " + std::to_string(a.connect_s) + " s");
  }
  int successes = 0;
  for (int e = 0; e < a.episodes; ++e) {
    const dds::TwinEpisodeResult r = node.run_episode(a.seed + static_cast<std::uint64_t>(e), e);
    successes += r.success;
    std::printf(
        "twin-node episode seed %llu: %s after %d steps; executed %lld, held %lld (watchdog "
        "holds %lld, max hold latency %.0f ms); chunks %s\n",
        static_cast<unsigned long long>(r.seed), r.success ? "SUCCESS" : "failure", r.steps,
        static_cast<long long>(r.executed), static_cast<long long>(r.held),
        static_cast<long long>(r.watchdog_holds), 1e3 * r.max_hold_latency_s,
        r.chunk_counts.c_str());
    std::fflush(stdout);
  }
  std::printf("twin-node: %d of %d episodes succeeded\n", successes, a.episodes);
}

}  // namespace

void register_twin_node_command(CLI::App& app) {
  auto args = std::make_shared<TwinNodeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "twin-node", "The Bullet twin as the robot over Cyclone DDS (cameras out, chunks in)");
  cmd->add_option("--task", args->node.task, "hang_mug or insert_pencil");
  cmd->add_option("--split", args->node.split, "instance split: train or test");
  cmd->add_option("--fixture", args->node.fixture,
                  "mug tree / sharpener: train (the paper's fixed fixture) or test (held out)");
  cmd->add_option(
      "--object-yaw", args->node.object_yaw,
      "the object's yaw at reset: default (the task's range) or full (the full circle)");
  cmd->add_option("--camera-rig", args->node.camera_rig,
                  "the twin's camera rig: front or around (sim_bullet/camera_rig.h); the one the "
                  "policy's demonstrations were rendered with (gendp deploy prints it)");
  cmd->add_option("--seed", args->seed, "first episode's seed");
  cmd->add_option("--episodes", args->episodes, "episodes (seeds seed, seed + 1, ...)");
  cmd->add_option("--max-steps", args->node.max_steps, "steps per episode (0: the task's)");
  cmd->add_option("--domain", args->domain, "DDS domain id");
  cmd->add_flag("--loopback", args->loopback, "loopback-only DDS (no multicast; one machine)");
  cmd->add_option("--hold-ms", args->hold_ms,
                  "the arm's watchdog: hold when no valid chunk came for this long");
  cmd->add_option("--first-chunk-timeout", args->node.first_chunk_timeout_s,
                  "seconds to wait for an episode's first chunk");
  cmd->add_option("--connect", args->connect_s, "seconds to wait for a subscriber");
  cmd->add_flag("--no-labels", args->no_labels, "do not publish the twin's label images");
  cmd->callback([args] { run_twin_node(*args); });
}

}  // namespace gendp::tools
