#pragma once
// The whole GenDP policy in libtorch: obs_encoder (PointNet2Encoder) + model
// (ConditionalUnet1D), with the parameter names of core/policy_weights.h, the DDPM
// training loss, and a sampling loop with the same schedule as the runtime and injected
// noise (so it can be compared with core/policy.h step for step).
#include <torch/torch.h>

#include <vector>

#include "core/policy_config.h"
#include "train/conditional_unet1d_module.h"
#include "train/point_encoder_module.h"

namespace gendp::train {

class PolicyNetImpl : public torch::nn::Module {
 public:
  explicit PolicyNetImpl(const PolicyConfig& config);
  const PolicyConfig& config() const { return config_; }

  // fields (B, n_obs_steps, in_channels, num_points) -> global condition
  // (B, n_obs_steps · feature_dim), frame-major as Diffusion Policy's reshape(B, -1), then
  // privileged (B, privileged_dim) when the config has privileged twin state (undefined
  // otherwise), as core/policy.h lays it out.
  torch::Tensor encode(const torch::Tensor& fields, const torch::Tensor& privileged = {});
  // sample (B, horizon, action_dim), t (B) -> predicted noise (B, horizon, action_dim).
  torch::Tensor predict_noise(const torch::Tensor& sample, const torch::Tensor& t,
                              const torch::Tensor& global_cond);

  PointNet2Encoder obs_encoder{nullptr};
  ConditionalUnet1D model{nullptr};

 private:
  PolicyConfig config_;
};
TORCH_MODULE(PolicyNet);

// alphas_cumprod of squaredcos_cap_v2 for T steps (kernels/diffusion_schedule.h), float64.
torch::Tensor alphas_cumprod_tensor(int num_train_timesteps);

// DDPM forward process: sqrt(ab_t)·x0 + sqrt(1 - ab_t)·noise (float32 coefficients, as
// diffusers' add_noise on a float32 alphas_cumprod). x0, noise (B, H, D); t (B) int64.
torch::Tensor add_noise(const torch::Tensor& alphas_cumprod, const torch::Tensor& x0,
                        const torch::Tensor& noise, const torch::Tensor& t);

// Diffusion Policy's training loss: MSE between `noise` and the prediction for the noised
// normalised actions at timesteps t. fields (B, n_obs, C, N), actions (B, H, D), privileged
// as encode().
torch::Tensor noise_prediction_loss(PolicyNet& net, const torch::Tensor& fields,
                                    const torch::Tensor& actions, const torch::Tensor& noise,
                                    const torch::Tensor& t, const torch::Tensor& privileged = {});

// The sampling loop of the runtime, in libtorch with the scheduler arithmetic in float64
// (an independent double-precision evaluation of diffusers' DDPM / DDIM eta = 0 formulas):
// x_T (B, H, D); step_noise[k] (B, H, D) is the DDPM noise of inference step k (unused for
// DDIM and at t = 0). Returns x_0 (B, H, D) float32 in normalised units.
torch::Tensor sample_actions(PolicyNet& net, const torch::Tensor& global_cond,
                             const torch::Tensor& x_t,
                             const std::vector<torch::Tensor>& step_noise);

}  // namespace gendp::train
