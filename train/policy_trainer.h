#pragma once
// The training loop of the policy (issue 6): DDPM noise-prediction loss, AdamW, cosine LR
// with warm-up, EMA of the weights, optional gradient clipping, periodic validation, and
// checkpoints that resume bit-exactly.
//
// Determinism. Every random draw of optimiser step k (which windows form the batch, the
// diffusion timesteps, the noise, dropout) comes from generators seeded by (seed, k), not
// from a stream that runs through the whole run, so a run resumed from the checkpoint of
// step k continues exactly as the uninterrupted run (same thread count assumed: libtorch's
// CPU reductions are deterministic for a fixed number of threads).
//
// Batches are drawn with replacement (uniform over all sample windows, Diffusion Policy's
// sequence windows with edge padding, unless start_frames weights the episodes' starts); an
// "epoch" is reported as windows / batch steps.
#include <torch/torch.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/normalizer.h"
#include "core/policy_config.h"
#include "train/ema.h"
#include "train/policy_model.h"
#include "train/sequence_sampler.h"

namespace gendp::train {

struct TrainConfig {
  std::int64_t steps = 3000;
  int batch_size = 64;
  double lr = 1e-4;
  double beta1 = 0.95, beta2 = 0.999;
  double weight_decay = 1e-6;
  std::int64_t warmup_steps = 500;
  EmaConfig ema;
  double grad_clip_norm = 0;  // 0 = off
  std::uint64_t seed = 0;
  std::int64_t checkpoint_every = 500;
  std::int64_t val_every = 200;
  int val_batches = 4;  // batches of validation windows per evaluation (fixed windows)
  std::int64_t log_every = 10;
  int threads = 2;  // libtorch intra-op threads
  double val_ratio = 0.1;
  // One rotation per grasp of the symmetric gripper (train/gripper_half_turns.h): the targets'
  // half-turn representatives are made consistent before training. Off by default: the
  // bundled policies were trained without it, and it did not help in the one experiment.
  bool symmetric_gripper = false;
  // Random planar motion of each training sample (train/scene_augmentation.h): xy shift
  // uniform in +-augment_shift_m, yaw about the world z in +-augment_yaw_deg. 0 = off.
  double augment_shift_m = 0;
  double augment_yaw_deg = 0;
  bool augments() const { return augment_shift_m > 0 || augment_yaw_deg > 0; }
  // Dropout before the encoder's last Linear while training (spec §4: 0.4). Inference never
  // drops, so this changes only how the weights are learned.
  double encoder_dropout = 0.4;
  // Episode starts drawn more often (train/sequence_sampler.h, start_weighted_cdf): windows
  // whose last observed frame is before start_frames are start_weight times as likely as the
  // others. 0 / 1 = uniform, as Diffusion Policy and the bundled policies.
  std::int64_t start_frames = 0;
  double start_weight = 1;
  bool weights_starts() const { return start_frames > 0 && start_weight != 1; }

  // Throws InitError naming the field.
  void validate() const;
};

// One episode, already turned into what the policy sees: fields (T, 3 + S, N) float32 and
// the 10-D-per-arm actions (T, action_dim) float32, unnormalised; for a policy with privileged
// twin state (PolicyConfig::privileged) its privileged_dim() floats, the same for every frame.
struct EpisodeTensors {
  std::string name;
  torch::Tensor fields;
  torch::Tensor actions;
  torch::Tensor privileged;  // (privileged_dim) float32; undefined without privileged state
};

struct TrainProgress {
  std::int64_t step = 0, total = 0;
  double loss = 0, lr = 0, samples_per_s = 0;
  std::optional<double> val_loss;
  std::optional<double> val_action_mm;  // see validation_action_error_mm()
};

class PolicyTrainer {
 public:
  // Validates shapes (InitError naming the episode and what differs). The action
  // normaliser comes from the training episodes' actions (min/max per dimension).
  PolicyTrainer(const PolicyConfig& policy, const TrainConfig& train,
                std::vector<EpisodeTensors> train_episodes,
                std::vector<EpisodeTensors> val_episodes);

  // Runs until config.steps or until *stop becomes true (then checkpoints and returns).
  // `on_log` is called every log_every steps and after each validation.
  void run(const std::string& checkpoint_dir, const std::atomic<bool>* stop,
           const std::function<void(const TrainProgress&)>& on_log);

  // Restores model, optimiser, EMA and step from a checkpoint file written by run().
  void load_checkpoint(const std::string& path);
  void save_checkpoint(const std::string& path);
  // The latest checkpoint in dir ("" if none).
  static std::string latest_checkpoint(const std::string& dir);

  // Mean loss over the fixed validation windows (EMA weights), or nullopt without
  // validation episodes.
  std::optional<double> validation_loss();
  // The open-loop check Diffusion Policy logs as its action error: chunks sampled by the EMA
  // weights with the configured sampler (fixed noise) on up to one batch of the validation
  // windows, against the demonstrated actions: mean xyz distance of the executed rows
  // (n_obs_steps - 1 .. + n_action_steps), in mm. The loss alone hides a policy that
  // ignores its observation; this does not. nullopt without validation episodes.
  std::optional<double> validation_action_error_mm();
  // Loss of one training batch at step k's draws (current weights, no update).
  double batch_loss(std::int64_t k);

  // The EMA weights as a network (for export and evaluation).
  PolicyNet ema_network();
  const MinMaxNormalizer& action_normalizer() const { return normalizer_; }
  std::int64_t step() const { return step_; }
  PolicyNet& network() { return net_; }
  std::int64_t train_windows() const { return static_cast<std::int64_t>(windows_.size()); }
  // Action blocks (frame x arm, train + validation) whose rotation was replaced by its
  // half-turn (TrainConfig::symmetric_gripper).
  std::int64_t half_turned_blocks() const { return half_turned_blocks_; }

 private:
  struct Batch {
    torch::Tensor fields, actions;  // (B, n_obs, C, N), (B, H, A) normalised
    torch::Tensor privileged;       // (B, privileged_dim); undefined without privileged state
  };
  Batch make_batch(const std::vector<EpisodeTensors>& eps, const std::vector<SampleWindow>& w,
                   const std::vector<std::int64_t>& pick,
                   std::int64_t augment_step = -1) const;  // >= 0: augment, step's draws
  std::vector<std::int64_t> draw_windows(std::int64_t k) const;
  torch::Tensor loss_at(std::int64_t k, PolicyNet& net, const Batch& b, std::uint64_t stream);
  void train_step();

  PolicyConfig policy_;
  TrainConfig cfg_;
  std::vector<EpisodeTensors> train_, val_;
  std::vector<SampleWindow> windows_, val_windows_;
  std::vector<double> window_cdf_;  // empty: uniform draws (TrainConfig::weights_starts)
  MinMaxNormalizer normalizer_;
  torch::Tensor act_scale_, act_offset_;
  PolicyNet net_{nullptr};
  std::unique_ptr<torch::optim::AdamW> opt_;
  std::unique_ptr<ParameterEma> ema_;
  std::int64_t step_ = 0;
  std::int64_t half_turned_blocks_ = 0;
  double last_loss_ = 0, last_lr_ = 0;
};

}  // namespace gendp::train
