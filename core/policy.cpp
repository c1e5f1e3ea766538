#include "core/policy.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/init_error.h"
#include "kernels/diffusion_schedule.h"
#include "kernels/philox.h"

namespace gendp {
namespace {

namespace k = kernels;

// Arena lifetimes: op 0 encodes the frames, op 1 samples, op 2 decodes.
constexpr int kOpEncode = 0, kOpSample = 1, kOpDecode = 2;

bool all_finite(const float* p, std::size_t n) {
  // Branch-free accumulation: the cost does not depend on where a NaN is.
  bool ok = true;
  for (std::size_t i = 0; i < n; ++i) ok &= std::isfinite(p[i]);
  return ok;
}

}  // namespace

std::unique_ptr<const PolicyModel> PolicyModel::load(const std::string& weights_path,
                                                     const PolicyConfig& config) {
  config.validate();
  return std::make_unique<const PolicyModel>(config, PolicyWeights::load(weights_path, config));
}

PolicyModel::PolicyModel(const PolicyConfig& config, PolicyWeights weights)
    : config_((config.validate(), config)),
      weights_(std::move(weights)),
      encoder_(config_.encoder, weights_),
      unet_(config_, weights_) {
  const auto& d = config_.diffusion;
  const auto T = static_cast<std::size_t>(d.num_train_timesteps);
  std::vector<double> betas(T), alphas(T);
  alphas_cumprod_.resize(T);
  k::ScheduleConfig sc;
  sc.schedule = k::BetaSchedule::kSquaredCosCapV2;
  if (!k::make_schedule(sc, betas, alphas, alphas_cumprod_)) {
    throw InitError("policy: squaredcos_cap_v2 schedule failed for " + std::to_string(T) +
                    " steps");
  }
  timesteps_.resize(static_cast<std::size_t>(d.num_inference_steps));
  if (!k::leading_timesteps(d.num_train_timesteps, 0, timesteps_)) {
    throw InitError("policy: no leading timesteps for diffusion.num_inference_steps = " +
                    std::to_string(d.num_inference_steps));
  }
  for (std::int32_t t : timesteps_) {
    const std::int32_t prev = k::previous_timestep(t, d.num_train_timesteps, d.num_inference_steps);
    bool ok = false;
    if (d.sampler == SamplerKind::kDdpm) {
      k::DdpmStepPlan p;
      ok = k::make_ddpm_step_plan(alphas_cumprod_, t, prev, {d.clip_sample, 1.0f}, p);
      ddpm_plans_.push_back(p);
    } else {
      k::DdimStepPlan p;
      ok = k::make_ddim_step_plan(alphas_cumprod_, t, prev, {d.clip_sample, 1.0f}, p);
      ddim_plans_.push_back(p);
    }
    if (!ok) {
      throw InitError("policy: no " + std::string(sampler_name(d.sampler)) +
                      " step plan for timestep " + std::to_string(t));
    }
  }
}

double PolicyModel::step_flops() const {
  return encoder_.flops() * config_.n_obs_steps +
         unet_.flops() * config_.diffusion.num_inference_steps;
}

PolicyData::Handles PolicyData::plan_buffers(const PolicyModel& model, ArenaPlan& plan) {
  const PolicyConfig& c = model.config();
  Handles h;
  const int workers = std::min(c.threads, c.n_obs_steps);
  for (int w = 0; w < workers; ++w) {
    h.encoder.push_back(
        model.encoder().plan(plan, "encoder" + std::to_string(w) + ".", kOpEncode, kOpEncode));
  }
  const auto chunk = static_cast<std::size_t>(c.horizon * c.action_dim());
  h.global_cond = plan.scratch_array<float>(
      "global_cond", static_cast<std::size_t>(c.global_cond_dim()), kOpEncode, kOpSample);
  h.trajectory = plan.scratch_array<float>("trajectory", chunk, kOpSample, kOpDecode);
  h.unet_in = plan.scratch_array<float>("unet_input", chunk, kOpSample, kOpSample);
  h.eps_cm = plan.scratch_array<float>("eps_channel_major", chunk, kOpSample, kOpSample);
  h.eps = plan.scratch_array<float>("eps", chunk, kOpSample, kOpSample);
  h.noise = plan.scratch_array<float>("noise", chunk, kOpSample, kOpSample);
  h.unet = model.unet().plan(plan, c.threads, kOpSample, kOpSample);
  // The outputs outlive the step: persistent.
  h.normalized = plan.persistent_array<float>("normalized_chunk", chunk);
  h.actions = plan.persistent_array<float>("action_chunk", chunk);
  h.decoded = plan.persistent_array<ArmAction>("decoded_chunk",
                                               static_cast<std::size_t>(c.horizon * c.arms));
  plan.freeze();
  return h;
}

PolicyData::PolicyData(const PolicyModel& model)
    : model_(model), handles_(plan_buffers(model, plan_)), arena_(plan_) {
  for (const auto& e : handles_.encoder) {
    encoder_buffers_.push_back(model.encoder().bind(arena_, e));
  }
  unet_buffers_ = model.unet().bind(arena_, handles_.unet);
  global_cond_ = arena_.view<float>(handles_.global_cond);
  trajectory_ = arena_.view<float>(handles_.trajectory);
  unet_in_ = arena_.view<float>(handles_.unet_in);
  eps_cm_ = arena_.view<float>(handles_.eps_cm);
  eps_ = arena_.view<float>(handles_.eps);
  noise_ = arena_.view<float>(handles_.noise);
  normalized_ = arena_.view<float>(handles_.normalized);
  actions_ = arena_.view<float>(handles_.actions);
  decoded_ = arena_.view<ArmAction>(handles_.decoded);
}

std::span<const float> PolicyData::execute() const {
  const PolicyConfig& c = model_.config();
  return std::span<const float>(actions_).subspan(
      static_cast<std::size_t>(c.action_start() * c.action_dim()),
      static_cast<std::size_t>(c.n_action_steps * c.action_dim()));
}

std::span<const ArmAction> PolicyData::execute_decoded() const {
  const PolicyConfig& c = model_.config();
  return std::span<const ArmAction>(decoded_).subspan(
      static_cast<std::size_t>(c.action_start() * c.arms),
      static_cast<std::size_t>(c.n_action_steps * c.arms));
}

void PolicyData::encode(std::span<const float* const> frames, Executor& ex,
                        std::span<const float> privileged) {
  const PolicyConfig& c = model_.config();
  const auto workers = static_cast<std::int64_t>(encoder_buffers_.size());
  const auto out_dim = static_cast<std::size_t>(c.encoder.feature_dim());
  auto run = [&](std::int64_t begin, std::int64_t end) {
    for (std::int64_t w = begin; w < end; ++w) {
      for (std::int64_t f = w; f < c.n_obs_steps; f += workers) {
        model_.encoder().encode(frames[static_cast<std::size_t>(f)],
                                encoder_buffers_[static_cast<std::size_t>(w)],
                                global_cond_.data() + static_cast<std::size_t>(f) * out_dim);
      }
    }
  };
  if (workers > 1 && ex.threads() > 1) {
    ex.parallel_for(workers, 1, run);
  } else {
    run(0, workers);
  }
  const std::size_t features = static_cast<std::size_t>(c.n_obs_steps) * out_dim;
  const std::size_t tail = std::min(privileged.size(), global_cond_.size() - features);
  if (tail > 0)
    std::memcpy(global_cond_.data() + features, privileged.data(), tail * sizeof(float));
}

void PolicyData::predict_noise(const float* x, float t, const float* global_cond, float* eps,
                               Executor& ex) {
  model_.unet().predict(x, t, global_cond, unet_buffers_, eps, ex);
}

StepStatus sample_impl(const PolicyModel& model, PolicyData& data, const float* global_cond,
                       std::uint64_t seed, const float* noise, Executor& ex) {
  const PolicyConfig& c = model.config();
  data.has_action_ = false;
  const auto H = static_cast<std::size_t>(c.horizon);
  const auto D = static_cast<std::size_t>(c.action_dim());
  float* x = data.trajectory_.data();
  if (noise) {
    std::memcpy(x, noise, H * D * sizeof(float));
  } else {
    k::philox_normal(seed, 0, 0, data.trajectory_);
  }
  const bool ddpm = c.diffusion.sampler == SamplerKind::kDdpm;
  const std::size_t steps = model.timesteps_.size();
  // The global half of the U-Net's FiLM conditioning is the same for every denoising step.
  model.unet_.prepare_global(global_cond, data.unet_buffers_, ex);
  for (std::size_t s = 0; s < steps; ++s) {
    // (horizon × action_dim) -> (action_dim × horizon) for the U-Net, and back.
    for (std::size_t h = 0; h < H; ++h) {
      for (std::size_t d = 0; d < D; ++d) data.unet_in_[d * H + h] = x[h * D + d];
    }
    model.unet_.predict_prepared(data.unet_in_.data(), static_cast<float>(model.timesteps_[s]),
                                 data.unet_buffers_, data.eps_cm_.data(), ex);
    for (std::size_t h = 0; h < H; ++h) {
      for (std::size_t d = 0; d < D; ++d) data.eps_[h * D + d] = data.eps_cm_[d * H + h];
    }
    if (ddpm) {
      const k::DdpmStepPlan& p = model.ddpm_plans_[s];
      if (p.add_noise && noise) {
        std::memcpy(data.noise_.data(), noise + (1 + s) * H * D, H * D * sizeof(float));
      } else if (p.add_noise) {
        k::philox_normal(seed, 1 + s, 0, data.noise_);
      }
      (void)k::ddpm_step(
          p, data.eps_, data.trajectory_,
          p.add_noise ? std::span<const float>(data.noise_) : std::span<const float>(),
          data.trajectory_);
    } else {
      (void)k::ddim_step(model.ddim_plans_[s], data.eps_, data.trajectory_, data.trajectory_);
    }
  }
  if (!all_finite(x, H * D)) return {StepCode::kNonFiniteInput, "sampled action is not finite"};
  std::memcpy(data.normalized_.data(), x, H * D * sizeof(float));
  model.weights_.action_normalizer().unnormalize(data.normalized_, data.actions_);
  if (!decode_actions(data.actions_, static_cast<std::size_t>(c.arms), data.decoded_)) {
    return {StepCode::kNonFiniteInput, "decoded action is not finite"};
  }
  data.has_action_ = true;
  return StepStatus::success();
}

StepStatus policy_sample(const PolicyModel& model, PolicyData& data, const float* global_cond,
                         std::uint64_t seed, Executor& ex) {
  return sample_impl(model, data, global_cond, seed, nullptr, ex);
}

StepStatus policy_sample_with_noise(const PolicyModel& model, PolicyData& data,
                                    const float* global_cond, const float* noise, Executor& ex) {
  return sample_impl(model, data, global_cond, 0, noise, ex);
}

StepStatus policy_step(const PolicyModel& model, PolicyData& data,
                       std::span<const float* const> frames, std::uint64_t seed, Executor& ex,
                       std::span<const float> privileged) {
  const PolicyConfig& c = model.config();
  data.has_action_ = false;
  if (frames.size() != static_cast<std::size_t>(c.n_obs_steps)) {
    return {StepCode::kBadInput, "frame count differs from n_obs_steps"};
  }
  if (privileged.size() != static_cast<std::size_t>(c.privileged_dim())) {
    return {StepCode::kBadInput, "privileged state length differs from privileged_dim"};
  }
  if (!all_finite(privileged.data(), privileged.size())) {
    return {StepCode::kNonFiniteInput, "privileged state"};
  }
  const auto n = static_cast<std::size_t>(c.encoder.in_channels) *
                 static_cast<std::size_t>(c.encoder.num_points);
  bool finite = true;
  for (const float* f : frames) {
    if (f == nullptr) return {StepCode::kBadInput, "null field frame"};
    finite &= all_finite(f, n);
  }
  if (!finite) return {StepCode::kNonFiniteInput, "field observation"};
  data.encode(frames, ex, privileged);
  return policy_sample(model, data, data.global_cond_.data(), seed, ex);
}

}  // namespace gendp
