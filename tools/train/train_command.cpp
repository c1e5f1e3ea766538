// gendp train: demonstration episodes -> cached fields -> a trained policy weight file.
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/init_error.h"
#include "core/reference_descriptors.h"
#include "platform/heap_reuse.h"
#include "platform/training_curves.h"
#include "support/demo_camera_rig.h"
#include "support/demo_privileged_state.h"
#include "support/progress_bar.h"
#include "support/task_config.h"
#include "train/episode_dataset.h"
#include "train/policy_export.h"
#include "train/policy_trainer.h"
#include "train/train_config_yaml.h"

namespace gendp::tools {

namespace fs = std::filesystem;

namespace {

// Ctrl-C: the loop notices between steps, checkpoints and exits. The handler only sets this
// flag (async-signal-safe); it is the tool's one global.
std::atomic<bool> g_stop{false};
extern "C" void on_sigint(int) {
  g_stop.store(true);
}

struct TrainOptions {
  std::string config, data, out, cache = "cache/fields";
  std::vector<std::string> overrides;
  bool resume = false, skip_bad = false, export_checkpoint = false;
};

void run_train(const TrainOptions& o) {
  keep_freed_memory_in_heap();  // ~5x samples/s (platform/heap_reuse.h)
  TaskConfig task = load_task_config(o.config, o.overrides);
  const train::TrainConfig tc = train::parse_train_config(task.root, task.source);
  fs::create_directories(o.out);
  const fs::path ckpt_dir = fs::path(o.out) / "checkpoints";
  if (!o.resume && !o.export_checkpoint && fs::exists(ckpt_dir) &&
      !train::PolicyTrainer::latest_checkpoint(ckpt_dir.string()).empty()) {
    throw InitError("train: '" + o.out +
                    "' already has checkpoints; pass --resume to continue "
                    "or choose another --out");
  }
  // Before the field precompute (minutes on a large dataset), not after it.
  const std::string latest = o.resume || o.export_checkpoint
                                 ? train::PolicyTrainer::latest_checkpoint(ckpt_dir.string())
                                 : std::string();
  if ((o.resume || o.export_checkpoint) && latest.empty()) {
    throw InitError(std::string("train ") + (o.resume ? "--resume" : "--export-checkpoint") +
                    ": no checkpoint in '" + ckpt_dir.string() + "'");
  }
  if (!o.export_checkpoint) {  // (an export leaves the run's record alone)
    std::ofstream cfg(fs::path(o.out) / "config.yaml");
    cfg << task.resolved_yaml;
  }

  // Episodes, split by episode.
  const auto files = train::list_episode_files(o.data);
  const auto val_mask =
      train::validation_mask(static_cast<int>(files.size()), tc.val_ratio, tc.seed);
  std::vector<std::string> train_files, val_files;
  for (std::size_t i = 0; i < files.size(); ++i)
    (val_mask[i] ? val_files : train_files).push_back(files[i]);
  // The cameras the demonstrations were rendered with travel with the policy, so that eval
  // renders the same ones (support/demo_camera_rig.h).
  auto metadata = task.policy_metadata();
  if (const std::string rig = demonstrations_camera_rig(files); !rig.empty()) {
    metadata[kCameraRigMetadataKey] = rig;
    std::fprintf(stderr, "demonstrations: twin camera rig %s\n", rig.c_str());
  }

  train::DatasetSpec spec;
  spec.pipeline = task.field.pipeline;
  spec.urdf_path = task.field.robot.urdf;
  spec.reference_descriptors = task.refs;
  spec.cache_dir = o.cache;
  spec.backbone_key = task.backbone_key();
  spec.make_backbone = [&task]() { return task.make_backbone().backbone_owner(); };
  train::DatasetReport report;
  ProgressBar fields_bar("fields", static_cast<std::int64_t>(files.size()));
  auto progress = [&](int done, int) { fields_bar.update(done); };
  auto train_eps = train::load_episode_tensors(train_files, spec, o.skip_bad, &report, progress);
  auto val_eps = train::load_episode_tensors(val_files, spec, o.skip_bad, &report, progress);
  fields_bar.finish();
  std::fprintf(stderr,
               "episodes: %d loaded (%d train, %d validation), %d skipped, %d from the cache; "
               "field precompute %.1f s (%.2f s per computed episode); backbone: %s\n",
               report.loaded, static_cast<int>(train_eps.size()), static_cast<int>(val_eps.size()),
               report.skipped, report.cache_hits, report.precompute_seconds,
               report.loaded > report.cache_hits
                   ? report.precompute_seconds / (report.loaded - report.cache_hits)
                   : 0.0,
               task.backbone_label().c_str());
  for (const auto& m : report.skipped_messages) std::fprintf(stderr, "  skipped: %s\n", m.c_str());
  if (train_eps.empty()) throw InitError("train: no usable training episodes in '" + o.data + "'");

  if (task.policy.privileged != PrivilegedState::kNone) {
    // A twin-only diagnostic: each episode's state from its provenance (demo_privileged_state.h).
    std::map<std::string, std::string> path_of;
    for (const auto& f : files) path_of[fs::path(f).filename().string()] = f;
    for (auto* eps : {&train_eps, &val_eps}) {
      for (auto& e : *eps) {
        const auto v = demo_privileged_state(task.policy.privileged, path_of.at(e.name));
        e.privileged = torch::tensor(std::vector<float>(v.begin(), v.end()), torch::kFloat);
      }
    }
    std::fprintf(stderr,
                 "privileged twin state %s in the global condition (a diagnostic; deploy refuses "
                 "this policy)\n",
                 privileged_state_name(task.policy.privileged));
  }

  train::PolicyTrainer trainer(task.policy, tc, std::move(train_eps), std::move(val_eps));
  if (tc.symmetric_gripper) {
    std::fprintf(stderr,
                 "symmetric gripper: %lld of %lld frames' target rotations replaced by their "
                 "half-turn about the TCP z (one rotation per grasp)\n",
                 static_cast<long long>(trainer.half_turned_blocks()),
                 static_cast<long long>(report.frames));
  }
  if (tc.augments()) {
    std::fprintf(stderr,
                 "augmentation: each sample moved by a random xy shift of up to %.3f m and yaw "
                 "of up to %.1f deg (field points and targets together)\n",
                 tc.augment_shift_m, tc.augment_yaw_deg);
  }
  std::int64_t start = 0;
  if (o.resume || o.export_checkpoint) {
    trainer.load_checkpoint(latest);
    start = trainer.step();
    std::fprintf(stderr, "%s %s (step %lld)\n", o.resume ? "resumed from" : "loaded",
                 latest.c_str(), static_cast<long long>(start));
  }
  if (o.export_checkpoint) {  // an intermediate policy to replay or evaluate; no training
    const std::string path =
        (fs::path(o.out) / ("policy_step_" + std::to_string(start) + ".safetensors")).string();
    auto ema = trainer.ema_network();
    train::export_policy(ema, trainer.action_normalizer(), path, metadata);
    std::printf("wrote %s (EMA weights of step %lld)\n", path.c_str(),
                static_cast<long long>(start));
    return;
  }
  TrainingCurves curves((fs::path(o.out) / "curves.csv").string(), o.resume, start);
  g_stop = false;
  auto previous = std::signal(SIGINT, on_sigint);
  ProgressBar bar("train", tc.steps, start);
  char extra[160];
  trainer.run(ckpt_dir.string(), &g_stop, [&](const train::TrainProgress& p) {
    curves.add({p.step, p.loss, p.lr, p.val_loss, p.val_action_mm});
    std::snprintf(extra, sizeof extra, "loss %.4f  lr %.2e  %.1f samples/s%s", p.loss, p.lr,
                  p.samples_per_s, p.val_loss ? "" : "");
    if (p.val_loss) {
      std::fprintf(stderr,
                   "\nstep %lld: validation loss %.4f, executed chunk rows %.1f mm from the "
                   "demonstrations\n",
                   static_cast<long long>(p.step), *p.val_loss,
                   p.val_action_mm ? *p.val_action_mm : 0.0);
    }
    bar.update(p.step, extra);
  });
  std::signal(SIGINT, previous);
  if (g_stop && trainer.step() < tc.steps)
    bar.stop_at(trainer.step(), extra);
  else
    bar.finish(extra);
  curves.plot_png((fs::path(o.out) / "curves.png").string(), fs::path(o.out).filename().string());
  if (g_stop && trainer.step() < tc.steps) {
    std::fprintf(stderr, "interrupted at step %lld: checkpoint written; continue with --resume\n",
                 static_cast<long long>(trainer.step()));
    return;
  }
  const std::string policy_path = (fs::path(o.out) / "policy.safetensors").string();
  auto ema = trainer.ema_network();
  train::export_policy(ema, trainer.action_normalizer(), policy_path, metadata);
  std::printf("wrote %s (EMA weights, action normaliser, task config; backbone %s)\n",
              policy_path.c_str(), task.backbone_label().c_str());
}

}  // namespace

void register_train_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "train",
      "Train a policy: episodes (HDF5, authors' layout) -> fields (computed once, cached) -> "
      "DDPM training with EMA -> <out>/policy.safetensors");
  auto o = std::make_shared<TrainOptions>();
  cmd->add_option("--config", o->config,
                  "Task config YAML (field, robot, backbone, refs, policy, train sections), "
                  "e.g. configs/hang_mug.yaml")
      ->required();
  cmd->add_option("--data", o->data, "Folder of episode_<k>.hdf5 files (gendp collect writes them)")
      ->required();
  cmd->add_option("--out", o->out,
                  "Run folder: config.yaml, checkpoints/, curves.csv/.png, policy.safetensors")
      ->required();
  cmd->add_option("--set", o->overrides,
                  "Override a config value, e.g. --set train.steps=500 (repeatable; the key "
                  "must exist in the config)");
  cmd->add_option("--cache", o->cache, "Field cache folder (entries keyed by episode + config)")
      ->capture_default_str();
  cmd->add_flag("--resume", o->resume, "Continue from the latest checkpoint in <out>/checkpoints");
  cmd->add_flag("--export-checkpoint", o->export_checkpoint,
                "Write the latest checkpoint's EMA weights as <out>/policy_step_<k>.safetensors "
                "and exit (to replay or evaluate a run that is still training)");
  cmd->add_flag("--skip-bad", o->skip_bad,
                "Skip episodes that fail to load (corrupt, missing key or view) with a warning "
                "and a count, instead of stopping");
  cmd->callback([o] { run_train(*o); });
}

}  // namespace gendp::tools
