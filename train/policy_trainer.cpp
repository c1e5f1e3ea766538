#include "train/policy_trainer.h"

#include <chrono>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>

#include "core/init_error.h"
#include "kernels/philox.h"
#include "train/blas_threads.h"
#include "train/gripper_half_turns.h"
#include "train/lr_schedule.h"
#include "train/scene_augmentation.h"

namespace gendp::train {

namespace fs = std::filesystem;

void TrainConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& why) {
    throw InitError("train config: " + field + " " + why);
  };
  if (steps < 1) bad("steps", "must be >= 1");
  if (batch_size < 1) bad("batch_size", "must be >= 1");
  if (!(lr > 0)) bad("lr", "must be > 0");
  if (!(beta1 >= 0 && beta1 < 1)) bad("beta1", "must be in [0, 1)");
  if (!(beta2 >= 0 && beta2 < 1)) bad("beta2", "must be in [0, 1)");
  if (!(weight_decay >= 0)) bad("weight_decay", "must be >= 0");
  if (warmup_steps < 0) bad("warmup_steps", "must be >= 0");
  if (!(ema.power > 0)) bad("ema.power", "must be > 0");
  if (!(ema.max_decay >= 0 && ema.max_decay < 1)) bad("ema.max_decay", "must be in [0, 1)");
  if (!(grad_clip_norm >= 0)) bad("grad_clip_norm", "must be >= 0 (0 = off)");
  if (checkpoint_every < 1) bad("checkpoint_every", "must be >= 1");
  if (val_every < 1) bad("val_every", "must be >= 1");
  if (val_batches < 1) bad("val_batches", "must be >= 1");
  if (log_every < 1) bad("log_every", "must be >= 1");
  if (threads < 1) bad("threads", "must be >= 1");
  if (!(val_ratio >= 0 && val_ratio < 1)) bad("val_ratio", "must be in [0, 1)");
  if (!(augment_shift_m >= 0 && augment_shift_m <= 0.2))
    bad("augment_shift_m", "must be in [0, 0.2] m");
  if (!(augment_yaw_deg >= 0 && augment_yaw_deg <= 180))
    bad("augment_yaw_deg", "must be in [0, 180] degrees");
  if (!(encoder_dropout >= 0 && encoder_dropout < 1)) bad("encoder_dropout", "must be in [0, 1)");
  if (start_frames < 0) bad("start_frames", "must be >= 0 (0 = off)");
  if (!(start_weight >= 1 && start_weight <= 100)) bad("start_weight", "must be in [1, 100]");
}

namespace {

// A 64-bit seed for the torch generator of (run seed, step, purpose).
std::uint64_t draw_seed(std::uint64_t seed, std::int64_t step, std::uint64_t purpose) {
  std::uint32_t w[2];
  kernels::philox_uint32(seed ^ (purpose * 0x9E3779B97F4A7C15ull), static_cast<std::uint64_t>(step),
                         0, std::span<std::uint32_t>(w, 2));
  return (static_cast<std::uint64_t>(w[0]) << 32 | w[1]) & 0x7FFFFFFFFFFFFFFFull;
}

constexpr std::uint64_t kPurposeWindows = 1, kPurposeNoise = 2, kPurposeVal = 3,
                        kPurposeValSample = 4, kPurposeAugment = 5;

void check_episode(const EpisodeTensors& e, const PolicyConfig& p) {
  const std::string who = "episode '" + e.name + "': ";
  if (!e.fields.defined() || e.fields.dim() != 3 || e.fields.scalar_type() != torch::kFloat) {
    throw InitError(who + "fields must be a float32 (T, C, N) tensor");
  }
  if (e.fields.size(1) != p.encoder.in_channels || e.fields.size(2) != p.encoder.num_points) {
    throw InitError(who + "fields are (" + std::to_string(e.fields.size(1)) + ", " +
                    std::to_string(e.fields.size(2)) + ") per frame, the policy expects (" +
                    std::to_string(p.encoder.in_channels) + ", " +
                    std::to_string(p.encoder.num_points) + ")");
  }
  if (!e.actions.defined() || e.actions.dim() != 2 || e.actions.scalar_type() != torch::kFloat ||
      e.actions.size(1) != p.action_dim()) {
    throw InitError(who + "actions must be float32 (T, " + std::to_string(p.action_dim()) + ")");
  }
  if (e.actions.size(0) != e.fields.size(0)) {
    throw InitError(who + "fields have " + std::to_string(e.fields.size(0)) + " frames, actions " +
                    std::to_string(e.actions.size(0)));
  }
  if (e.fields.size(0) < 1) throw InitError(who + "has no frames");
  if (!torch::isfinite(e.fields).all().item<bool>() ||
      !torch::isfinite(e.actions).all().item<bool>()) {
    throw InitError(who + "contains NaN or inf");
  }
  const int pd = p.privileged_dim();
  if (pd == 0 && e.privileged.defined() && e.privileged.numel() > 0) {
    throw InitError(who + "has privileged state, but the policy config has privileged: none");
  }
  if (pd > 0 && (!e.privileged.defined() || e.privileged.dim() != 1 ||
                 e.privileged.scalar_type() != torch::kFloat || e.privileged.size(0) != pd ||
                 !torch::isfinite(e.privileged).all().item<bool>())) {
    throw InitError(who + "privileged state (" + privileged_state_name(p.privileged) +
                    ") must be " + std::to_string(pd) + " finite float32 values");
  }
}

std::vector<SampleWindow> windows_of(const std::vector<EpisodeTensors>& eps,
                                     const PolicyConfig& p) {
  std::vector<std::int64_t> lengths;
  for (const auto& e : eps) lengths.push_back(e.fields.size(0));
  return make_sample_windows(lengths, std::vector<bool>(eps.size(), true), p.horizon,
                             p.n_obs_steps - 1, p.n_action_steps - 1);
}

}  // namespace

PolicyTrainer::PolicyTrainer(const PolicyConfig& policy, const TrainConfig& train,
                             std::vector<EpisodeTensors> train_episodes,
                             std::vector<EpisodeTensors> val_episodes)
    : policy_(policy),
      cfg_(train),
      train_(std::move(train_episodes)),
      val_(std::move(val_episodes)) {
  policy_.validate();
  cfg_.validate();
  if (train_.empty()) throw InitError("training: no training episodes");
  for (const auto& e : train_) check_episode(e, policy_);
  for (const auto& e : val_) check_episode(e, policy_);
  if (policy_.privileged != PrivilegedState::kNone && cfg_.augment_yaw_deg > 0) {
    // The motion would turn the scene but not the yaw the policy is told.
    throw InitError("training: augment_yaw_deg with privileged state " +
                    std::string(privileged_state_name(policy_.privileged)) + " is not supported");
  }
  if (cfg_.symmetric_gripper) {
    const Eigen::Vector3d u = half_turn_reference_axis(train_, policy_.arms);
    for (auto* eps : {&train_, &val_})
      for (auto& e : *eps)
        half_turned_blocks_ += canonicalize_half_turns(e.actions, policy_.arms, u);
  }
  windows_ = windows_of(train_, policy_);
  val_windows_ = windows_of(val_, policy_);
  if (windows_.empty()) {
    throw InitError("training: the episodes are too short for horizon " +
                    std::to_string(policy_.horizon));
  }
  if (cfg_.weights_starts()) {
    window_cdf_ =
        start_weighted_cdf(windows_, policy_.n_obs_steps - 1, cfg_.start_frames, cfg_.start_weight);
  }
  // Action statistics over every training frame.
  std::vector<torch::Tensor> acts;
  for (const auto& e : train_) acts.push_back(e.actions);
  const auto all = torch::cat(acts, 0);
  const auto mn = std::get<0>(all.min(0)).contiguous(), mx = std::get<0>(all.max(0)).contiguous();
  normalizer_ = MinMaxNormalizer({mn.data_ptr<float>(), static_cast<std::size_t>(mn.numel())},
                                 {mx.data_ptr<float>(), static_cast<std::size_t>(mx.numel())},
                                 "action normalizer");
  act_scale_ = torch::from_blob(const_cast<float*>(normalizer_.scale().data()),
                                {static_cast<long>(normalizer_.dim())}, torch::kFloat)
                   .clone();
  act_offset_ = torch::from_blob(const_cast<float*>(normalizer_.offset().data()),
                                 {static_cast<long>(normalizer_.dim())}, torch::kFloat)
                    .clone();

  torch::set_num_threads(cfg_.threads);
  set_blas_threads(1);  // torch threads the ops; BLAS workers would only spin (blas_threads.h)
  torch::manual_seed(draw_seed(cfg_.seed, -1, 0));  // weight initialisation
  net_ = PolicyNet(policy_);
  net_->obs_encoder->set_head_dropout(cfg_.encoder_dropout);
  opt_ = std::make_unique<torch::optim::AdamW>(net_->parameters(),
                                               torch::optim::AdamWOptions(cfg_.lr)
                                                   .betas({cfg_.beta1, cfg_.beta2})
                                                   .weight_decay(cfg_.weight_decay));
  ema_ = std::make_unique<ParameterEma>(*net_, cfg_.ema);
}

std::vector<std::int64_t> PolicyTrainer::draw_windows(std::int64_t k) const {
  std::vector<std::uint32_t> words(cfg_.batch_size);
  kernels::philox_uint32(draw_seed(cfg_.seed, k, kPurposeWindows), 0, 0, words);
  std::vector<std::int64_t> pick(cfg_.batch_size);
  const auto n = static_cast<std::uint64_t>(windows_.size());
  for (int i = 0; i < cfg_.batch_size; ++i) {
    pick[i] = window_cdf_.empty() ? static_cast<std::int64_t>(words[i] % n)
                                  : pick_window(window_cdf_, words[i]);
  }
  return pick;
}

PolicyTrainer::Batch PolicyTrainer::make_batch(const std::vector<EpisodeTensors>& eps,
                                               const std::vector<SampleWindow>& w,
                                               const std::vector<std::int64_t>& pick,
                                               std::int64_t augment_step) const {
  std::vector<torch::Tensor> fields, actions, privileged;
  fields.reserve(pick.size());
  actions.reserve(pick.size());
  for (std::int64_t i : pick) {
    const SampleWindow& win = w[i];
    const EpisodeTensors& e = eps[win.episode];
    std::vector<std::int64_t> obs_frames, act_frames;
    for (int s = 0; s < policy_.n_obs_steps; ++s) obs_frames.push_back(win.frame_of_slot(s));
    for (int s = 0; s < policy_.horizon; ++s) act_frames.push_back(win.frame_of_slot(s));
    fields.push_back(e.fields.index_select(0, torch::tensor(obs_frames, torch::kLong)));
    actions.push_back(e.actions.index_select(0, torch::tensor(act_frames, torch::kLong)));
    if (policy_.privileged_dim() > 0) privileged.push_back(e.privileged);
  }
  if (augment_step >= 0 && cfg_.augments()) {
    // Three words per sample, one stream per step: a resumed run draws the same motions.
    std::vector<std::uint32_t> words(3 * pick.size());
    kernels::philox_uint32(draw_seed(cfg_.seed, augment_step, kPurposeAugment), 0, 0, words);
    const double max_yaw = cfg_.augment_yaw_deg * std::numbers::pi / 180.0;
    for (std::size_t i = 0; i < pick.size(); ++i) {
      const auto m = draw_planar_motion(std::span<const std::uint32_t, 3>(&words[3 * i], 3),
                                        cfg_.augment_shift_m, max_yaw);
      apply_planar_motion(m, fields[i], actions[i], policy_.arms);
    }
  }
  Batch b;
  b.fields = torch::stack(fields);
  if (!privileged.empty()) b.privileged = torch::stack(privileged);
  // Same float arithmetic as core/normalizer.h: x * scale + offset.
  b.actions = torch::stack(actions) * act_scale_ + act_offset_;
  return b;
}

torch::Tensor PolicyTrainer::loss_at(std::int64_t k, PolicyNet& net, const Batch& b,
                                     std::uint64_t purpose) {
  // One generator state per (step, purpose): noise, timesteps and dropout of step k.
  torch::manual_seed(draw_seed(cfg_.seed, k, purpose));
  const auto B = b.actions.size(0);
  auto noise = torch::randn(b.actions.sizes());
  auto t = torch::randint(0, policy_.diffusion.num_train_timesteps, {B}, torch::kLong);
  return noise_prediction_loss(net, b.fields, b.actions, noise, t, b.privileged);
}

double PolicyTrainer::batch_loss(std::int64_t k) {
  torch::NoGradGuard g;
  net_->eval();
  const auto b = make_batch(train_, windows_, draw_windows(k));
  return loss_at(k, net_, b, kPurposeNoise).item<double>();
}

void PolicyTrainer::train_step() {
  const std::int64_t k = step_;
  net_->train();
  const double lr = cfg_.lr * cosine_warmup_factor(k, cfg_.warmup_steps, cfg_.steps);
  for (auto& group : opt_->param_groups()) {
    static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
  }
  const auto b = make_batch(train_, windows_, draw_windows(k), k);
  opt_->zero_grad();
  auto loss = loss_at(k, net_, b, kPurposeNoise);
  loss.backward();
  if (cfg_.grad_clip_norm > 0) {
    torch::nn::utils::clip_grad_norm_(net_->parameters(), cfg_.grad_clip_norm);
  }
  opt_->step();
  ema_->update(*net_);
  ++step_;
  last_loss_ = loss.item<double>();
  last_lr_ = lr;
}

std::optional<double> PolicyTrainer::validation_loss() {
  if (val_windows_.empty()) return std::nullopt;
  torch::NoGradGuard g;
  PolicyNet ema_net = ema_network();
  ema_net->eval();
  const std::int64_t total =
      std::min<std::int64_t>(static_cast<std::int64_t>(val_windows_.size()),
                             static_cast<std::int64_t>(cfg_.val_batches) * cfg_.batch_size);
  double sum = 0;
  std::int64_t count = 0;
  for (std::int64_t start = 0, batch = 0; start < total; start += cfg_.batch_size, ++batch) {
    std::vector<std::int64_t> pick;
    for (std::int64_t i = start; i < std::min(total, start + cfg_.batch_size); ++i) {
      // Evenly strided over all validation windows: the same windows every evaluation.
      pick.push_back(i * static_cast<std::int64_t>(val_windows_.size()) / total);
    }
    const auto b = make_batch(val_, val_windows_, pick);
    const double l = loss_at(batch, ema_net, b, kPurposeVal).item<double>();
    sum += l * static_cast<double>(pick.size());
    count += static_cast<std::int64_t>(pick.size());
  }
  return sum / static_cast<double>(count);
}

std::optional<double> PolicyTrainer::validation_action_error_mm() {
  if (val_windows_.empty()) return std::nullopt;
  torch::NoGradGuard g;
  PolicyNet ema_net = ema_network();
  const auto n = static_cast<std::int64_t>(val_windows_.size());
  const std::int64_t total = std::min<std::int64_t>(n, cfg_.batch_size);
  std::vector<std::int64_t> pick;
  for (std::int64_t i = 0; i < total; ++i) pick.push_back(i * n / total);
  const auto b = make_batch(val_, val_windows_, pick);
  // The same noise at every evaluation, so the curve moves only with the weights.
  torch::manual_seed(draw_seed(cfg_.seed, 0, kPurposeValSample));
  const auto shape = b.actions.sizes();
  const auto x_t = torch::randn(shape);
  const int steps = policy_.diffusion.sampler == SamplerKind::kDdim
                        ? policy_.diffusion.num_inference_steps
                        : policy_.diffusion.num_train_timesteps;
  std::vector<torch::Tensor> noise;
  for (int k = 0; k < steps; ++k) noise.push_back(torch::randn(shape));
  const auto x0 = sample_actions(ema_net, ema_net->encode(b.fields, b.privileged), x_t, noise);
  // World units: the inverse of x * scale + offset.
  const auto pred = (x0 - act_offset_) / act_scale_, truth = (b.actions - act_offset_) / act_scale_;
  const auto rows = pred.narrow(1, policy_.action_start(), policy_.n_action_steps);
  const auto want = truth.narrow(1, policy_.action_start(), policy_.n_action_steps);
  double sum = 0;
  for (int a = 0; a < policy_.arms; ++a) {
    const auto d = rows.narrow(2, a * 10, 3) - want.narrow(2, a * 10, 3);
    sum += d.pow(2).sum(2).sqrt().mean().item<double>();
  }
  return 1000.0 * sum / policy_.arms;
}

PolicyNet PolicyTrainer::ema_network() {
  PolicyNet net(policy_);
  ema_->copy_to(*net);
  net->eval();
  return net;
}

void PolicyTrainer::save_checkpoint(const std::string& path) {
  torch::serialize::OutputArchive root;
  torch::serialize::OutputArchive model, optim, ema;
  for (const auto& p : net_->named_parameters()) model.write(p.key(), p.value());
  for (const auto& b : net_->named_buffers()) model.write(b.key(), b.value(), /*is_buffer=*/true);
  opt_->save(optim);
  for (const auto& [name, t] : ema_->values()) ema.write(name, t);
  root.write("model", model);
  root.write("optimizer", optim);
  root.write("ema", ema);
  root.write("step", torch::tensor(step_, torch::kLong));
  root.write("ema_updates", torch::tensor(ema_->updates(), torch::kLong));
  root.write("ema_last_decay", torch::tensor(ema_->last_decay(), torch::kDouble));
  root.write("seed", torch::tensor(static_cast<std::int64_t>(cfg_.seed), torch::kLong));
  // Written under a temporary name and renamed: a crash never leaves a half checkpoint.
  const std::string tmp = path + ".tmp";
  root.save_to(tmp);
  fs::rename(tmp, path);
}

void PolicyTrainer::load_checkpoint(const std::string& path) {
  if (!fs::exists(path)) throw InitError("checkpoint '" + path + "': no such file");
  torch::serialize::InputArchive root;
  try {
    root.load_from(path);
  } catch (const c10::Error& e) {
    throw InitError("checkpoint '" + path + "': cannot read (" +
                    std::string(e.what_without_backtrace()) + ")");
  }
  auto read = [&](torch::serialize::InputArchive& a, const std::string& key, torch::Tensor& dst,
                  bool buffer) {
    torch::Tensor t;
    if (!a.try_read(key, t, buffer)) {
      throw InitError("checkpoint '" + path + "': tensor \"" + key + "\" missing");
    }
    if (!t.sizes().equals(dst.sizes())) {
      throw InitError("checkpoint '" + path + "': tensor \"" + key + "\" has the wrong shape");
    }
    torch::NoGradGuard g;
    dst.copy_(t);
  };
  torch::serialize::InputArchive model, optim, ema;
  if (!root.try_read("model", model) || !root.try_read("optimizer", optim) ||
      !root.try_read("ema", ema)) {
    throw InitError("checkpoint '" + path + "': missing model/optimizer/ema sections");
  }
  for (auto& p : net_->named_parameters()) read(model, p.key(), p.value(), false);
  for (auto& b : net_->named_buffers()) read(model, b.key(), b.value(), true);
  opt_->load(optim);
  std::vector<std::pair<std::string, torch::Tensor>> ema_values;
  for (const auto& [name, t] : ema_->values()) {
    torch::Tensor dst = torch::empty_like(t);
    read(ema, name, dst, false);
    ema_values.emplace_back(name, dst);
  }
  torch::Tensor step, updates, decay, seed;
  if (!root.try_read("step", step) || !root.try_read("ema_updates", updates) ||
      !root.try_read("ema_last_decay", decay) || !root.try_read("seed", seed)) {
    throw InitError("checkpoint '" + path + "': missing step / EMA counters / seed");
  }
  if (static_cast<std::uint64_t>(seed.item<std::int64_t>()) != cfg_.seed) {
    throw InitError("checkpoint '" + path + "': written with seed " +
                    std::to_string(seed.item<std::int64_t>()) + ", this run has seed " +
                    std::to_string(cfg_.seed));
  }
  ema_->set_state(updates.item<std::int64_t>(), decay.item<double>(), ema_values);
  step_ = step.item<std::int64_t>();
}

std::string PolicyTrainer::latest_checkpoint(const std::string& dir) {
  std::string best;
  std::int64_t best_step = -1;
  if (!fs::is_directory(dir)) return best;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    // step_<k>.pt
    if (name.rfind("step_", 0) != 0 || entry.path().extension() != ".pt") continue;
    try {
      const std::int64_t k = std::stoll(name.substr(5, name.size() - 8));
      if (k > best_step) best_step = k, best = entry.path().string();
    } catch (const std::exception&) {
    }
  }
  return best;
}

void PolicyTrainer::run(const std::string& checkpoint_dir, const std::atomic<bool>* stop,
                        const std::function<void(const TrainProgress&)>& on_log) {
  fs::create_directories(checkpoint_dir);
  auto checkpoint = [&] {
    save_checkpoint(
        (fs::path(checkpoint_dir) / ("step_" + std::to_string(step_) + ".pt")).string());
  };
  auto t0 = std::chrono::steady_clock::now();
  std::int64_t samples = 0;
  while (step_ < cfg_.steps) {
    if (stop && stop->load()) break;
    train_step();
    samples += cfg_.batch_size;
    const bool val_now = step_ % cfg_.val_every == 0 || step_ == cfg_.steps;
    if (step_ % cfg_.log_every == 0 || val_now) {
      TrainProgress p;
      p.step = step_;
      p.total = cfg_.steps;
      p.loss = last_loss_;
      p.lr = last_lr_;
      const double dt =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      p.samples_per_s = dt > 0 ? static_cast<double>(samples) / dt : 0;
      if (val_now) {
        p.val_loss = validation_loss();
        p.val_action_mm = validation_action_error_mm();
      }
      if (on_log) on_log(p);
    }
    if (step_ % cfg_.checkpoint_every == 0 || step_ == cfg_.steps) checkpoint();
  }
  if (stop && stop->load() && step_ < cfg_.steps) checkpoint();
}

}  // namespace gendp::train
