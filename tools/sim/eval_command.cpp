// gendp eval --policy FILE --task T --split {train,test} --episodes N --seed-start S --out DIR
//            [--shard k/n] [--videos K] [--threads T]
// Closed-loop rollouts in the twin with the static runtime (sim::PolicyRollout: the robot's
// ObservationPipeline + policy_step), success per the seed's criteria (spec §7), the success
// rate with a 95 % Wilson interval, a per-instance breakdown, per-stage latency p50/p99, the
// first K rollouts as videos and the first episode's semantic-field pictures.
// Writes DIR/eval.json, DIR/eval.md, DIR/videos/episode_<seed>.mp4, DIR/traces/, DIR/field/.
// Seeds S .. S + N - 1 (this shard's share: index i with i % n == k). Demonstrations use
// seeds from 0 (gendp collect); evaluate on seeds far from them (the README uses 100000+).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "platform/thread_pool.h"
#include "platform/video_file.h"
#include "sim_bullet/episode_outcome.h"
#include "sim_bullet/policy_rollout.h"
#include "sim_bullet/twin_revision.h"
#include "support/command_args.h"
#include "support/demo_camera_rig.h"
#include "support/field_picture_set.h"
#include "support/policy_bundle.h"

namespace gendp::tools {
namespace {

namespace fs = std::filesystem;

struct EvalArgs {
  std::string policy, task, split = "test", fixture = "train", out, shard = "0/1";
  std::string object_yaw = "default";  // sim::TaskConfig::object_yaw
  std::string camera_rig;              // "" = the policy's (support/demo_camera_rig.h)
  std::int64_t episodes = 50, seed_start = 100000;
  int videos = 3, traces = 3, threads = 0, video_view = 2, stop_on_success = 0, action_steps = 0;
  int oracle_takeover = -1, oracle_takeover_at_step = -1;
  std::vector<std::string> overrides;
};

struct Wilson {
  double rate, low, high;
};

// 95 % Wilson score interval of s successes in n trials.
Wilson wilson(std::int64_t s, std::int64_t n) {
  if (n == 0) return {0, 0, 1};
  const double z = 1.959963984540054, p = static_cast<double>(s) / n, nn = static_cast<double>(n);
  const double d = 1 + z * z / nn;
  const double c = (p + z * z / (2 * nn)) / d;
  const double h = z / d * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn));
  return {p, std::max(0.0, c - h), std::min(1.0, c + h)};
}

// Nearest-rank percentile (q in (0, 1]); 0 for no samples.
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
}

void run_eval(const EvalArgs& a) {
  if (a.episodes < 1) throw InitError("--episodes must be >= 1");
  if (a.split != "train" && a.split != "test")
    throw InitError("--split must be train or test, got '" + a.split + "'");
  std::int64_t shard_k = 0, shard_n = 1;
  parse_shard(a.shard, shard_k, shard_n);
  require_writable_dir(a.out);

  // --action-steps K is shorthand for --set policy.n_action_steps=K (validated with the rest).
  std::vector<std::string> overrides = a.overrides;
  if (a.action_steps > 0)
    overrides.push_back("policy.n_action_steps=" + std::to_string(a.action_steps));
  PolicyBundle bundle = load_policy_bundle(a.policy, a.threads, overrides);
  const TaskConfig& tc = bundle.task;
  const std::string task = a.task.empty() ? tc.task : a.task;
  if (task != tc.task) {
    throw InitError("--task " + task + ": policy '" + a.policy + "' was trained for '" + tc.task +
                    "'");
  }
  const std::string sampler =
      std::string(tc.policy.diffusion.sampler == SamplerKind::kDdim ? "DDIM-" : "DDPM-") +
      std::to_string(tc.policy.diffusion.num_inference_steps);
  BackboneInstance backbone;
  if (tc.backbone) backbone = tc.make_backbone();
  ThreadPool pool(tc.policy.threads);
  sim::TaskConfig twin;
  twin.split = a.split;
  twin.fixture = a.fixture;  // validated with the rest of the twin's config by the task
  twin.object_yaw = a.object_yaw;
  twin.robot_urdf = tc.field.robot.urdf;
  sim::PolicyRolloutOptions opt;
  const std::string camera_rig = resolve_camera_rig(a.camera_rig, bundle.camera_rig, a.policy);
  opt.cameras = sim::camera_rig_preset(camera_rig);
  opt.video_view = a.videos > 0 ? a.video_view : -1;
  opt.keep_first_field = true;
  opt.stable_success_steps = a.stop_on_success;
  opt.oracle_takeover = a.oracle_takeover;
  opt.oracle_takeover_at_step = a.oracle_takeover_at_step;
  sim::PolicyRollout rollout(task, twin, *bundle.model, tc.field.pipeline, backbone.backbone.get(),
                             tc.refs, pool, opt);
  const std::string label = tc.backbone_label();
  const std::string yaw_range = sim::make_task(task, twin)->yaw_range().text();
  // A policy told the twin's state (a diagnostic, core/policy_config.h) says so everywhere.
  const std::string privileged = privileged_state_name(tc.policy.privileged);
  if (tc.policy.privileged != PrivilegedState::kNone) {
    std::printf("the policy is given privileged twin state: %s (a diagnostic, not deployable)\n",
                privileged.c_str());
  }
  std::printf(
      "eval %s (%s split, %s fixture, object yaw %s, camera rig %s) with %s: backbone %s, %s, %d "
      "thread(s)\n",
      task.c_str(), a.split.c_str(), a.fixture.c_str(), yaw_range.c_str(), camera_rig.c_str(),
      a.policy.c_str(), label.c_str(), sampler.c_str(), tc.policy.threads);

  nlohmann::json episodes = nlohmann::json::array();
  std::map<std::string, std::pair<int, int>> per_instance;  // instance -> (successes, runs)
  std::map<std::string, int> outcomes;                      // outcome name -> episodes
  int left_table = 0;
  sim::StageTimes all;
  std::vector<double> fields_ms, policy_ms;
  std::int64_t successes = 0, runs = 0, failed_steps = 0, ik_misses = 0;
  // The criterion held at some step: how the authors' code scores (the maximum of the per-step
  // reward over the episode, GenDP's MultiStepWrapper); the spec and the paper's text judge the
  // final state, which `successes` counts.
  std::int64_t met_any_step = 0;
  std::int64_t successes_held = 0;  // successes whose object the hand still holds at the end
  const auto t_start = std::chrono::steady_clock::now();
  for (std::int64_t i = 0; i < a.episodes; ++i) {
    if (i % shard_n != shard_k) continue;
    const auto seed = static_cast<std::uint64_t>(a.seed_start + i);
    rollout.record_video(runs < a.videos);
    const sim::PolicyEpisode ep = rollout.run(seed);
    ++runs;
    successes += ep.success ? 1 : 0;
    met_any_step += ep.first_success_step >= 0 ? 1 : 0;
    successes_held += ep.success && ep.held_at_end ? 1 : 0;
    failed_steps += ep.failed_steps;
    ik_misses += ep.ik_misses;
    const sim::EpisodeSummary summary = sim::summarize_episode(ep.trace);
    ++outcomes[sim::outcome_name(summary.outcome)];
    left_table += summary.left_table ? 1 : 0;
    auto& pi = per_instance[ep.instance];
    pi.first += ep.success ? 1 : 0;
    pi.second += 1;
    const auto& t = ep.times;
    for (std::size_t k = 0; k < t.field.size(); ++k)
      fields_ms.push_back(t.features[k] + t.field[k]);
    std::vector<double> ep_policy;  // encoder + denoising per chunk of this episode
    for (std::size_t k = 0; k < t.denoise.size(); ++k)
      ep_policy.push_back(t.encoder[k] + t.denoise[k]);
    policy_ms.insert(policy_ms.end(), ep_policy.begin(), ep_policy.end());
    all.features.insert(all.features.end(), t.features.begin(), t.features.end());
    all.field.insert(all.field.end(), t.field.begin(), t.field.end());
    all.encoder.insert(all.encoder.end(), t.encoder.begin(), t.encoder.end());
    all.denoise.insert(all.denoise.end(), t.denoise.begin(), t.denoise.end());
    std::printf("  seed %llu  %-18s %s  %3d steps  %2d chunks  policy p50 %.1f ms%s%s%s\n",
                static_cast<unsigned long long>(seed), ep.instance.c_str(),
                ep.success ? "success" : "FAILURE", ep.steps, ep.chunks, percentile(ep_policy, 0.5),
                ep.held_at_end ? "  object still in the hand" : "",
                ep.failed_steps ? "  failed steps: " : "",
                ep.failed_steps
                    ? (std::to_string(ep.failed_steps) + " (" + ep.first_error + ")").c_str()
                    : "");
    std::fflush(stdout);
    std::string video;
    if (runs <= a.videos && !ep.video.empty()) {
      fs::create_directories(fs::path(a.out) / "videos");
      video = (fs::path(a.out) / "videos" / ("episode_" + std::to_string(seed) + ".mp4")).string();
      write_video(video, ep.video, ep.video_height, ep.video_width, 10.0);
      write_contact_sheet(video.substr(0, video.size() - 4) + "_sheet.png", ep.video,
                          ep.video_height, ep.video_width);
    }
    std::string trace;
    if (runs <= a.traces) {
      fs::create_directories(fs::path(a.out) / "traces");
      trace = (fs::path(a.out) / "traces" / ("episode_" + std::to_string(seed) + ".csv")).string();
      sim::write_trace_csv(trace, ep.trace);
    }
    if (runs == 1 && !ep.first_field.empty()) {
      std::vector<PictureView> pics;
      const auto& cams = rollout.cameras();
      const auto& fc = tc.field.pipeline.field;
      for (std::size_t v = 0; v < cams.size(); ++v)
        pics.push_back(
            {fc.views[v], cams[v], {ep.first_colors[v].data(), cams[v].height, cams[v].width}});
      write_field_pictures((fs::path(a.out) / "field").string(), ep.first_field, fc, pics,
                           {0.3, -0.7, 0.7}, 2);
    }
    episodes.push_back({{"seed", seed},
                        {"instance", ep.instance},
                        {"object_xy", ep.object_xy},
                        {"object_yaw", ep.object_yaw},
                        {"success", ep.success},
                        {"first_success_step", ep.first_success_step},
                        {"takeover_step", ep.takeover_step},
                        {"outcome", sim::outcome_name(summary.outcome)},
                        {"object_max_rise_m", summary.max_rise_m},
                        {"object_final_rise_m", summary.final_rise_m},
                        {"left_table", summary.left_table},
                        {"held_at_end", ep.held_at_end},
                        {"steps", ep.steps},
                        {"chunks", ep.chunks},
                        {"failed_steps", ep.failed_steps},
                        {"ik_misses", ep.ik_misses},
                        {"first_error", ep.first_error},
                        {"video", video},
                        {"trace", trace}});
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const Wilson w = wilson(successes, runs);
  const Wilson w_any = wilson(met_any_step, runs);
  auto stage = [](const std::vector<double>& v) {
    return nlohmann::json{
        {"p50_ms", percentile(v, 0.5)}, {"p99_ms", percentile(v, 0.99)}, {"samples", v.size()}};
  };
  nlohmann::json instances = nlohmann::json::object();
  for (const auto& [id, sr] : per_instance)
    instances[id] = {{"successes", sr.first}, {"episodes", sr.second}};
  const nlohmann::json report = {{"policy", a.policy},
                                 {"task", task},
                                 {"split", a.split},
                                 {"fixture", a.fixture},
                                 {"object_yaw", a.object_yaw},
                                 {"object_yaw_range", yaw_range},
                                 {"backbone", label},
                                 {"twin_revision", sim::kTwinRevision},
                                 {"grasp_assist_aligns", twin.grasp_assist_aligns},
                                 {"camera_rig", camera_rig},
                                 {"privileged", privileged},
                                 {"seed_start", a.seed_start},
                                 {"episodes_requested", a.episodes},
                                 {"shard", a.shard},
                                 {"episodes", runs},
                                 {"successes", successes},
                                 {"success_rate", w.rate},
                                 {"wilson95", {w.low, w.high}},
                                 {"met_any_step", met_any_step},
                                 {"successes_held_at_end", successes_held},
                                 {"met_any_step_rate", w_any.rate},
                                 {"met_any_step_wilson95", {w_any.low, w_any.high}},
                                 {"failed_steps", failed_steps},
                                 {"ik_misses", ik_misses},
                                 {"per_instance", instances},
                                 {"latency",
                                  {{"features", stage(all.features)},
                                   {"field", stage(all.field)},
                                   {"fields_per_frame", stage(fields_ms)},
                                   {"encoder", stage(all.encoder)},
                                   {"denoise", stage(all.denoise)},
                                   {"policy_step", stage(policy_ms)}}},
                                 {"threads", tc.policy.threads},
                                 {"n_action_steps", tc.policy.n_action_steps},
                                 {"sampler", sampler},
                                 {"overrides", overrides},
                                 {"outcomes", outcomes},
                                 {"left_table", left_table},
                                 {"stop_on_success", a.stop_on_success},
                                 {"oracle_takeover", a.oracle_takeover},
                                 {"oracle_takeover_at_step", a.oracle_takeover_at_step},
                                 {"wall_s", wall_s},
                                 {"runs", episodes}};
  std::ofstream(fs::path(a.out) / "eval.json") << report.dump(2) << "\n";

  std::ofstream md(fs::path(a.out) / "eval.md");
  char line[512];
  md << "# Evaluation: " << task << ", " << a.split << " instances, " << a.fixture
     << " fixture, object yaw " << yaw_range << " (twin revision " << sim::kTwinRevision
     << ", camera rig " << camera_rig << ")\n\n";
  if (tc.policy.privileged != PrivilegedState::kNone) {
    md << "**Privileged twin state in the policy's condition: " << privileged
       << "** (a diagnostic; a robot does not observe it).\n\n";
  }
  md << "Policy `" << a.policy << "`, backbone **" << label << "**, seeds " << a.seed_start << " - "
     << (a.seed_start + a.episodes - 1) << " (shard " << a.shard << "); " << sampler << ", "
     << tc.policy.n_action_steps << " of each chunk's " << tc.policy.horizon << " actions executed"
     << (overrides.empty() ? "" : "; overrides: ");
  for (std::size_t i = 0; i < overrides.size(); ++i) md << (i ? ", " : "") << overrides[i];
  md << ".\n\n";
  if (a.oracle_takeover >= 0) {
    md << "**Diagnosis, not the policy's success rate:** `--oracle-takeover " << a.oracle_takeover
       << "` handed the arm to the oracle " << a.oracle_takeover
       << " steps after the policy's grasp had lifted the object " << sim::kTakeoverRiseM * 100
       << " cm.\n\n";
  }
  if (a.oracle_takeover_at_step >= 0) {
    md << "**Diagnosis, not the policy's success rate:** `--oracle-takeover-at-step "
       << a.oracle_takeover_at_step << "` handed the arm to the oracle at step "
       << a.oracle_takeover_at_step << " of every episode.\n\n";
  }
  std::snprintf(line, sizeof line,
                "**Success: %lld / %lld = %.1f %%** (95 %% Wilson interval %.1f - %.1f %%); "
                "%lld failed steps; %lld 50 Hz ticks whose IK did not converge (targets out of "
                "the arm's reach); wall time %.0f s.\n\n",
                static_cast<long long>(successes), static_cast<long long>(runs), 100 * w.rate,
                100 * w.low, 100 * w.high, static_cast<long long>(failed_steps),
                static_cast<long long>(ik_misses), wall_s);
  md << line;
  std::snprintf(line, sizeof line,
                "Criterion met at some step: %lld / %lld = %.1f %% (%.1f - %.1f %%), the way "
                "the authors' code scores (the best step of the episode); the success above is "
                "the final state's (spec §7).\n\n",
                static_cast<long long>(met_any_step), static_cast<long long>(runs),
                100 * w_any.rate, 100 * w_any.low, 100 * w_any.high);
  md << line;
  std::snprintf(line, sizeof line,
                "Of the successes, %lld end with the object still in the hand (the criterion "
                "is where the object is, so a held object there meets it: a Hang Mug mug held "
                "beside the branch is not hung; Insert Pencil's oracle holds the pencil in the "
                "sharpener to the end).\n\n",
                static_cast<long long>(successes_held));
  md << line;
  // The failure breakdown (sim/episode_outcome.h: from the object's traced heights and the
  // criterion per step).
  md << "| outcome | episodes |\n|---|---|\n";
  for (const sim::EpisodeOutcome o : sim::kAllOutcomes) {
    const char* name = sim::outcome_name(o);
    const auto it = outcomes.find(name);
    md << "| " << name << " | " << (it == outcomes.end() ? 0 : it->second) << " |\n";
  }
  md << "| (object left the table) | " << left_table << " |\n\n";
  md << "| instance | success |\n|---|---|\n";
  for (const auto& [id, sr] : per_instance)
    md << "| " << id << " | " << sr.first << " / " << sr.second << " |\n";
  md << "\n| stage (" << tc.policy.threads
     << " thread(s)) | p50 ms | p99 ms | samples |\n|---|---|---|---|\n";
  const std::pair<const char*, const std::vector<double>*> rows[] = {
      {"features (backbone)", &all.features},
      {"field", &all.field},
      {"encoder (n_obs frames)", &all.encoder},
      {"denoising", &all.denoise},
      {"policy step (encoder + denoising)", &policy_ms}};
  for (const auto& [name, v] : rows) {
    std::snprintf(line, sizeof line, "| %s | %.2f | %.2f | %zu |\n", name, percentile(*v, 0.5),
                  percentile(*v, 0.99), v->size());
    md << line;
  }
  std::string takeover_label;
  if (a.oracle_takeover >= 0)
    takeover_label =
        " (oracle takeover " + std::to_string(a.oracle_takeover) + " steps after the lift)";
  if (a.oracle_takeover_at_step >= 0)
    takeover_label = " (oracle takeover at step " + std::to_string(a.oracle_takeover_at_step) + ")";
  std::printf(
      "%s %s%s: %lld / %lld successes = %.1f %% (95 %% CI %.1f - %.1f %%; %lld with the object "
      "still in the hand), backbone %s; policy step p50 %.1f ms p99 %.1f ms; fields p50 %.1f ms; "
      "%.0f s; wrote %s/eval.{json,md}\n",
      task.c_str(), a.split.c_str(), takeover_label.c_str(), static_cast<long long>(successes),
      static_cast<long long>(runs), 100 * w.rate, 100 * w.low, 100 * w.high,
      static_cast<long long>(successes_held), label.c_str(), percentile(policy_ms, 0.5),
      percentile(policy_ms, 0.99), percentile(fields_ms, 0.5), wall_s, a.out.c_str());
}

}  // namespace

void register_eval_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval",
      "Closed-loop evaluation in the twin with the static runtime: success rate (95 % Wilson "
      "interval), per-instance breakdown, stage latency, videos -> <out>/eval.{json,md}");
  auto a = std::make_shared<EvalArgs>();
  cmd->add_option("--policy", a->policy,
                  "Weight file written by gendp train (carries its task config)")
      ->required();
  cmd->add_option("--task", a->task, "hang_mug or insert_pencil (default: the policy's task)");
  cmd->add_option("--split", a->split, "Object instances: train (seen) or test (unseen)")
      ->capture_default_str();
  cmd->add_option("--fixture", a->fixture,
                  "Mug tree / sharpener: train (the paper's fixed fixture) or test (held out)")
      ->capture_default_str();
  cmd->add_option("--object-yaw", a->object_yaw,
                  "The object's yaw at reset: default (the task's range; Hang Mug a 90-degree "
                  "window, handle towards the robot) or full (the full circle)")
      ->capture_default_str();
  cmd->add_option("--episodes", a->episodes, "Number of seeds")->capture_default_str();
  cmd->add_option("--seed-start", a->seed_start,
                  "First seed (demonstrations use seeds from 0: keep them apart)")
      ->capture_default_str();
  cmd->add_option("--camera-rig", a->camera_rig,
                  "the twin's camera rig: front or around (sim_bullet/camera_rig.h); default: "
                  "the one the policy's demonstrations were rendered with (front if its file "
                  "does not say), another is an error");
  cmd->add_option("--shard", a->shard, "k/n: run the seeds whose index i has i % n == k")
      ->capture_default_str();
  cmd->add_option("--out", a->out, "Output folder: eval.json, eval.md, videos/, field/")
      ->required();
  cmd->add_option("--videos", a->videos, "Write videos of the first K rollouts")
      ->capture_default_str();
  cmd->add_option("--traces", a->traces,
                  "Write per-step CSV traces (TCP, gripper, object position, success, object and "
                  "TCP orientation) of the "
                  "first K rollouts to <out>/traces/")
      ->capture_default_str();
  cmd->add_option("--video-view", a->video_view, "Camera index of the videos (0-3)")
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "Policy threads (default: the policy config's)");
  cmd->add_option("--action-steps", a->action_steps,
                  "Rows of each chunk executed before the next sample (default: the policy's "
                  "n_action_steps; the weights do not depend on it)");
  cmd->add_option("--set", a->overrides,
                  "key=value override of the policy file's task config, for inference-time keys "
                  "(e.g. policy.diffusion.sampler=ddpm, policy.diffusion.num_inference_steps=10)");
  cmd->add_option("--stop-on-success", a->stop_on_success,
                  "End an episode once success has held this many steps (0: run all 400 steps "
                  "and judge the final state, as spec §7)")
      ->capture_default_str();
  cmd->add_option("--oracle-takeover", a->oracle_takeover,
                  "Diagnosis: K steps after the policy's grasp has lifted the object 5 cm "
                  "the oracle takes the arm and hangs it (-1: never); tells grasp failures from "
                  "carry / hang failures, and how far into the carry the policy's states recover")
      ->check(CLI::Range(-1, 400))
      ->capture_default_str();
  cmd->add_option("--oracle-takeover-at-step", a->oracle_takeover_at_step,
                  "Diagnosis: the oracle takes the arm at this step of every episode "
                  "whatever the policy has done (re-grasping the object where it lies, or carrying "
                  "on with it in the hand); excludes --oracle-takeover (-1: never)")
      ->check(CLI::Range(-1, 400))
      ->capture_default_str();
  cmd->callback([a] { run_eval(*a); });
}

}  // namespace gendp::tools
