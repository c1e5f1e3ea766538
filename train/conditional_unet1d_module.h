#pragma once
// Diffusion Policy's ConditionalUnet1D as a libtorch module with the authors' parameter
// names (diffusion_step_encoder.{1,3}.*, down_modules.i.{0,1,2}.*, mid_modules.*, up_modules.*,
// final_conv.*). Sample layout (B, horizon, action_dim) as Diffusion Policy; see
// core/conditional_unet1d.h for the structure.
#include <torch/torch.h>

#include <vector>

#include "core/policy_config.h"

namespace gendp::train {

class SinusoidalPosEmbImpl : public torch::nn::Module {
 public:
  explicit SinusoidalPosEmbImpl(int dim) : dim_(dim) {}
  // t (B) -> (B, dim): [sin(t·f), cos(t·f)], f_i = exp(-i·ln(10000)/(dim/2 - 1)).
  torch::Tensor forward(torch::Tensor t);

 private:
  int dim_;
};
TORCH_MODULE(SinusoidalPosEmb);

class Conv1dBlockImpl : public torch::nn::Module {
 public:
  Conv1dBlockImpl(int in, int out, int kernel, int groups);
  torch::Tensor forward(torch::Tensor x) { return block->forward(x); }
  torch::nn::Sequential block{nullptr};  // Conv1d, GroupNorm, Mish
};
TORCH_MODULE(Conv1dBlock);

class ConditionalResidualBlock1DImpl : public torch::nn::Module {
 public:
  ConditionalResidualBlock1DImpl(int in, int out, int cond_dim, int kernel, int groups,
                                 bool predict_scale);
  torch::Tensor forward(torch::Tensor x, torch::Tensor cond);

  torch::nn::ModuleList blocks{nullptr};
  torch::nn::Sequential cond_encoder{nullptr};  // Mish, Linear
  torch::nn::Conv1d residual_conv{nullptr};     // only when in != out

 private:
  Conv1dBlock b0_{nullptr}, b1_{nullptr};
  int out_;
  bool predict_scale_;
};
TORCH_MODULE(ConditionalResidualBlock1D);

class Downsample1dImpl : public torch::nn::Module {
 public:
  explicit Downsample1dImpl(int dim);
  torch::Tensor forward(torch::Tensor x) { return conv->forward(x); }
  torch::nn::Conv1d conv{nullptr};
};
TORCH_MODULE(Downsample1d);

class Upsample1dImpl : public torch::nn::Module {
 public:
  explicit Upsample1dImpl(int dim);
  torch::Tensor forward(torch::Tensor x) { return conv->forward(x); }
  torch::nn::ConvTranspose1d conv{nullptr};
};
TORCH_MODULE(Upsample1d);

class ConditionalUnet1DImpl : public torch::nn::Module {
 public:
  explicit ConditionalUnet1DImpl(const PolicyConfig& config);
  // sample (B, horizon, action_dim), timesteps (B) (any numeric dtype), global_cond
  // (B, global_cond_dim) -> predicted noise (B, horizon, action_dim).
  torch::Tensor forward(torch::Tensor sample, torch::Tensor timesteps, torch::Tensor global_cond);

  torch::nn::Sequential diffusion_step_encoder{nullptr};
  torch::nn::ModuleList down_modules{nullptr}, mid_modules{nullptr}, up_modules{nullptr};
  torch::nn::Sequential final_conv{nullptr};

 private:
  struct Level {
    ConditionalResidualBlock1D r0{nullptr}, r1{nullptr};
    torch::nn::AnyModule resample;  // Downsample1d / Upsample1d, empty for Identity
  };
  std::vector<Level> down_, up_;
  std::vector<ConditionalResidualBlock1D> mid_;
};
TORCH_MODULE(ConditionalUnet1D);

}  // namespace gendp::train
