// gendp collect --task hang_mug --split train --episodes 200 --seed-start S --out DIR
//               [--shard k/n] [--no-images] [--traces K] [--grasp-mode K]
//               [--action-noise SIGMA_M [--noise-correlation RHO]]
//               [--takeover-policy FILE [--takeover-delay-max D | --takeover-at-step A:B]
//                [--threads T]]
// Runs the task's privileged-state oracle for seeds S .. S + episodes - 1 (this shard's share:
// the seeds whose index i has i % n == k) and writes every SUCCESSFUL run as
// DIR/episode_<seed>.hdf5 (authors' layout, platform/episode_file.h: written to a temporary
// name and renamed when complete, so an interrupted collect leaves only complete episodes).
// Failed runs are counted and reported, never written. A progress bar shows the count.
// --action-noise injects DART noise (sim_bullet/action_noise.h): the arm executes the oracle's
// command plus a drifting TCP offset of that standard deviation per axis, the episode records
// the clean command. --traces K writes the per-step trace of this shard's first K runs, failed
// or not, as DIR/traces/episode_<seed>.csv (the columns of gendp eval's traces, so an oracle run
// and a policy run on the same seed compare).
//
// --takeover-policy FILE records DAgger-style recovery demonstrations instead: the
// policy drives the arm from the start, and d steps after its grasp has lifted the object the
// oracle takes over (sim::PolicyRollout's oracle_takeover; d drawn per seed from 0 .. D by a
// hash of the seed). What is written is the episode from the takeover on, the oracle's
// commands as the actions, when the oracle then succeeds: demonstrations that start from the
// states the policy reaches rather than the oracle's own. Runs without a takeover (the policy
// never lifted the object, or let it go before d) are counted and not written.
// --takeover-at-step A:B instead has the oracle take over at an episode step drawn per seed from
// A .. B (oracle_takeover_at_step) whatever the policy is doing: while it reaches for the object
// or grasps it, the oracle grasps it afresh, so the approach and the grasp get recovery labels
// too; with the object already in the hand it carries on as above.
#include <CLI/CLI.hpp>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>

#include "core/init_error.h"
#include "platform/episode_file.h"
#include "platform/thread_pool.h"
#include "sim_bullet/demo_provenance.h"
#include "sim_bullet/oracle_rollout.h"
#include "sim_bullet/policy_rollout.h"
#include "support/command_args.h"
#include "support/demo_camera_rig.h"
#include "support/policy_bundle.h"
#include "support/progress_bar.h"

namespace gendp::tools {
namespace {

namespace fs = std::filesystem;

struct CollectArgs {
  std::string task = "hang_mug", split = "train", fixture = "train", out, shard = "0/1";
  std::string object_yaw = "default";  // sim::TaskConfig::object_yaw
  std::int64_t episodes = 200, seed_start = 0, traces = 0;
  bool no_images = false;
  int grasp_mode = -1;                      // -1: seed % modes (sim::RolloutOptions::grasp_mode)
  std::string takeover_policy, camera_rig;  // "" = front (a takeover policy's own rig)
  int takeover_delay_max = 120, threads = 0;
  std::string takeover_at_step;  // "A:B", empty: the delay after the lift
  sim::ActionNoiseConfig noise;
};

// <out>/traces/episode_<seed>.csv, the columns of gendp eval's traces.
void write_trace(const std::string& out, std::uint64_t seed, std::span<const sim::TraceRow> rows) {
  const fs::path dir = fs::path(out) / "traces";
  fs::create_directories(dir);
  sim::write_trace_csv((dir / ("episode_" + std::to_string(seed) + ".csv")).string(), rows);
}

// The takeover delay of a seed, uniform-ish over 0 .. max (splitmix64's finaliser).
int takeover_delay(std::uint64_t seed, int max) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return static_cast<int>(z % static_cast<std::uint64_t>(max + 1));
}

void run_takeover_collect(const CollectArgs& a, std::int64_t k, std::int64_t n) {
  if (a.no_images) throw InitError("--takeover-policy records images: drop --no-images");
  if (a.noise.enabled()) throw InitError("--takeover-policy does not take --action-noise");
  if (a.takeover_delay_max < 0) throw InitError("--takeover-delay-max must be >= 0");
  int step_min = -1, step_max = -1;
  if (!a.takeover_at_step.empty()) {
    int used = 0;
    const std::string& r = a.takeover_at_step;
    if (std::sscanf(r.c_str(), "%d:%d%n", &step_min, &step_max, &used) != 2 ||
        used != static_cast<int>(r.size()) || step_min < 0 || step_max < step_min) {
      throw InitError("--takeover-at-step wants A:B with 0 <= A <= B, got '" + r + "'");
    }
  }
  if (a.out.empty()) throw InitError("--out is required");
  require_writable_dir(a.out);
  PolicyBundle bundle = load_policy_bundle(a.takeover_policy, a.threads);
  const TaskConfig& tc = bundle.task;
  if (tc.task != a.task) {
    throw InitError("--takeover-policy '" + a.takeover_policy + "' was trained for '" + tc.task +
                    "', not --task " + a.task);
  }
  BackboneInstance backbone;
  if (tc.backbone) backbone = tc.make_backbone();
  ThreadPool pool(tc.policy.threads);
  sim::TaskConfig twin;
  twin.split = a.split;
  twin.fixture = a.fixture;
  twin.object_yaw = a.object_yaw;
  twin.robot_urdf = tc.field.robot.urdf;
  sim::PolicyRolloutOptions opt;
  opt.record_takeover = true;
  // --grasp-mode K: the oracle grasps and hangs / inserts in mode K, as the policy's own
  // demonstrations did, whatever grip the policy took (-1: the mode nearest the hand).
  opt.takeover_grasp_mode = a.grasp_mode;
  // The takeover policy sees the cameras it was trained with; the oracle's part is recorded
  // with them too.
  const std::string camera_rig =
      resolve_camera_rig(a.camera_rig, bundle.camera_rig, a.takeover_policy);
  opt.cameras = sim::camera_rig_preset(camera_rig);
  sim::PolicyRollout rollout(a.task, twin, *bundle.model, tc.field.pipeline,
                             backbone.backbone.get(), tc.refs, pool, opt);
  std::int64_t mine = 0;
  for (std::int64_t i = 0; i < a.episodes; ++i) mine += (i % n == k);
  ProgressBar bar("collect " + a.task + " (takeover)", mine);
  std::int64_t done = 0, written = 0, no_takeover = 0, failed = 0, frames = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t i = 0; i < a.episodes; ++i) {
    if (i % n != k) continue;
    const std::uint64_t seed = static_cast<std::uint64_t>(a.seed_start + i);
    if (step_min >= 0) {
      rollout.set_oracle_takeover_at_step(step_min + takeover_delay(seed, step_max - step_min));
    } else {
      rollout.set_oracle_takeover(takeover_delay(seed, a.takeover_delay_max));
    }
    sim::PolicyEpisode ep = rollout.run(seed);
    if (done < a.traces) {
      write_trace(a.out, seed, ep.trace);
    }
    if (ep.takeover_step < 0) {
      ++no_takeover;
    } else if (!ep.success) {
      ++failed;
    } else {
      ep.demo.provenance = sim::demo_provenance(
          a.task, twin, seed,
          "policy " + a.takeover_policy + " drove the arm, the oracle took over at episode step " +
              std::to_string(ep.takeover_step) + " (recorded from there)" +
              (a.grasp_mode >= 0 ? ", oracle grasp mode " + std::to_string(a.grasp_mode) : ""),
          camera_rig);
      write_episode(episode_path(a.out, static_cast<std::int64_t>(seed)), ep.demo);
      frames += ep.demo.frames;
      ++written;
    }
    ++done;
    bar.update(done, "ok " + std::to_string(written) + "  no takeover " +
                         std::to_string(no_takeover) + "  failed " + std::to_string(failed));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bar.finish("ok " + std::to_string(written));
  const std::string when =
      step_min >= 0 ? "at step " + std::to_string(step_min) + " - " + std::to_string(step_max)
                    : "delay 0 - " + std::to_string(a.takeover_delay_max) + " steps";
  std::printf(
      "collect %s (%s, takeover from %s, %s): %lld of %lld runs written to %s "
      "(%lld frames); %lld without a takeover, %lld where the oracle then failed; %.2f "
      "episodes/min\n",
      a.task.c_str(), a.split.c_str(), a.takeover_policy.c_str(), when.c_str(),
      static_cast<long long>(written), static_cast<long long>(done), a.out.c_str(),
      static_cast<long long>(frames), static_cast<long long>(no_takeover),
      static_cast<long long>(failed), 60.0 * done / std::max(wall, 1e-9));
}

void run_collect(const CollectArgs& a) {
  if (a.episodes < 1) throw InitError("--episodes must be >= 1");
  std::int64_t k = 0, n = 1;
  parse_shard(a.shard, k, n);
  if (a.traces < 0) throw InitError("--traces must be >= 0");
  if (!a.takeover_policy.empty()) return run_takeover_collect(a, k, n);
  if (!a.takeover_at_step.empty()) throw InitError("--takeover-at-step needs --takeover-policy");
  if (!a.no_images || a.traces > 0) {
    if (a.out.empty()) throw InitError("--out is required (unless --no-images without --traces)");
    require_writable_dir(a.out);
  }
  sim::TaskConfig cfg;
  cfg.split = a.split;
  cfg.fixture = a.fixture;
  cfg.object_yaw = a.object_yaw;
  sim::RolloutOptions opt;
  opt.record_images = !a.no_images;
  opt.action_noise = a.noise;
  opt.grasp_mode = a.grasp_mode;
  opt.cameras = sim::camera_rig_preset(a.camera_rig.empty() ? "front" : a.camera_rig);
  a.noise.validate();
  sim::OracleRollout rollout(a.task, cfg, opt);  // InitError for an unknown task / split

  std::int64_t mine = 0;
  for (std::int64_t i = 0; i < a.episodes; ++i) mine += (i % n == k);
  ProgressBar bar("collect " + a.task, mine);
  std::int64_t done = 0, written = 0, failed = 0, steps = 0;
  std::string failed_seeds;
  double physics_s = 0.0, noise_sq = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t i = 0; i < a.episodes; ++i) {
    if (i % n != k) continue;
    const std::uint64_t seed = static_cast<std::uint64_t>(a.seed_start + i);
    const auto t_ep = std::chrono::steady_clock::now();
    sim::RolloutResult r = rollout.run(seed);
    physics_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t_ep).count();
    steps += r.steps;
    if (done < a.traces) {
      write_trace(a.out, seed, r.trace);
    }
    noise_sq += r.noise_rms_m * r.noise_rms_m * r.steps;
    if (r.success) {
      // Without images an episode cannot be a demonstration: success is only counted.
      if (!a.no_images)
        write_episode(episode_path(a.out, static_cast<std::int64_t>(seed)), r.episode);
      ++written;
    } else {
      ++failed;
      failed_seeds +=
          (failed_seeds.empty() ? "" : " ") + std::to_string(seed) + " (" + r.instance + ")";
    }
    ++done;
    bar.update(done, "ok " + std::to_string(written) + "  failed " + std::to_string(failed));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bar.finish("ok " + std::to_string(written) + "  failed " + std::to_string(failed));
  std::printf(
      "collect %s (%s): %lld of %lld oracle runs succeeded and %s "
      "(%lld failed, not written); %.1f policy steps/s, %.2f episodes/min\n",
      a.task.c_str(), a.split.c_str(), static_cast<long long>(written),
      static_cast<long long>(done),
      a.no_images ? "were counted only (--no-images)" : ("were written to " + a.out).c_str(),
      static_cast<long long>(failed), steps / std::max(physics_s, 1e-9),
      60.0 * done / std::max(wall, 1e-9));
  if (a.noise.enabled()) {
    std::printf(
        "action noise: sigma %.4f m per axis, correlation %.3f; executed offset RMS (3-D norm) "
        "%.4f m\n",
        a.noise.position_sigma_m, a.noise.correlation,
        std::sqrt(noise_sq / std::max<double>(steps, 1)));
  }
  if (!failed_seeds.empty()) std::printf("failed seeds: %s\n", failed_seeds.c_str());
}

}  // namespace

void register_collect_command(CLI::App& app) {
  auto args = std::make_shared<CollectArgs>();
  CLI::App* cmd =
      app.add_subcommand("collect", "Oracle demonstrations of a twin task as HDF5 episodes");
  cmd->add_option("--task", args->task, "hang_mug or insert_pencil")->required();
  cmd->add_option("--split", args->split, "instance split: train or test");
  cmd->add_option("--fixture", args->fixture,
                  "mug tree / sharpener: train (the paper's fixed fixture) or test (held out)");
  cmd->add_option("--object-yaw", args->object_yaw,
                  "the object's yaw at reset: default (the task's range; Hang Mug a 90-degree "
                  "window, handle towards the robot) or full (the full circle)");
  cmd->add_option("--episodes", args->episodes, "number of seeds to run (before sharding)");
  cmd->add_option("--seed-start", args->seed_start, "first seed");
  cmd->add_option("--out", args->out, "output folder (created if missing)");
  cmd->add_option("--camera-rig", args->camera_rig,
                  "the twin's camera rig: front (default, all four on the +x side) or around "
                  "(top pair beside the robot base; sim_bullet/camera_rig.h)");
  cmd->add_option("--shard", args->shard, "k/n: run the seeds with index % n == k");
  cmd->add_option("--traces", args->traces,
                  "write per-step CSV traces (TCP, gripper, object position, success, object and "
                  "TCP orientation) of the "
                  "first K runs, failed or not, to <out>/traces/");
  cmd->add_flag("--no-images", args->no_images,
                "physics only: count oracle successes and time them, write nothing");
  cmd->add_option("--action-noise", args->noise.position_sigma_m,
                  "DART noise: sd (m) per axis of the executed TCP offset, in [0, 0.05]; 0 = off")
      ->check(CLI::Range(0.0, 0.05));
  cmd->add_option("--noise-correlation", args->noise.correlation,
                  "AR(1) coefficient of that offset per 10 Hz step, in [0, 1)")
      ->check(CLI::Range(0.0, 0.999999));
  cmd->add_option("--takeover-policy", args->takeover_policy,
                  "DAgger-style recovery demonstrations: this policy file drives the "
                  "arm, the oracle takes over a drawn delay after the policy's grasp lifted the "
                  "object, and the episode from the takeover on is written if the oracle succeeds");
  auto* delay = cmd->add_option("--takeover-delay-max", args->takeover_delay_max,
                                "with --takeover-policy: the largest delay (policy steps after "
                                "the lift); each seed draws one from 0 to it")
                    ->capture_default_str();
  cmd->add_option(
         "--takeover-at-step", args->takeover_at_step,
         "with --takeover-policy, instead of the delay after the lift: A:B, the oracle "
         "takes over at an episode step each seed draws from A to B, re-grasping the object "
         "if the policy does not hold it (recovery labels for the approach and grasp)")
      ->excludes(delay);
  cmd->add_option("--grasp-mode", args->grasp_mode,
                  "the oracle's grasp mode for every seed (0-2; the bundled Hang Mug policy's "
                  "demonstrations: 0); -1 (default) draws it per seed as seed % 3. With "
                  "--takeover-policy: the taking-over oracle's mode (-1: the one nearest the hand)")
      ->check(CLI::Range(-1, 2));
  cmd->add_option("--threads", args->threads,
                  "with --takeover-policy: policy threads (default: the policy config's)");
  cmd->callback([args] { run_collect(*args); });
}

}  // namespace gendp::tools
