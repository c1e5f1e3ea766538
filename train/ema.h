#pragma once
// Exponential moving average of a model's parameters, with Diffusion Policy's warm-up of
// the decay (EMAModel): for the k-th update (k = 0, 1, ...)
//   s = max(0, k - update_after_step - 1)
//   decay = 0                                   if s == 0
//         = clamp(1 - (1 + s / inv_gamma)^-power, min_decay, max_decay) otherwise
//   ema = decay * ema + (1 - decay) * param    (parameters that require grad)
//   ema = param                                (everything else: buffers, frozen params)
// The EMA copy is what gets exported and evaluated (the policy has no BatchNorm).
#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

namespace gendp::train {

struct EmaConfig {
  double power = 0.75;  // GenDP / Diffusion Policy config
  double inv_gamma = 1.0;
  double min_decay = 0.0;
  double max_decay = 0.9999;
  std::int64_t update_after_step = 0;
};

double ema_decay(const EmaConfig& c, std::int64_t update_index);

class ParameterEma {
 public:
  // Snapshots the current values of `model`'s parameters and buffers.
  ParameterEma(const torch::nn::Module& model, EmaConfig config);

  // One update from the model's current values; the k-th call uses ema_decay(config, k).
  void update(const torch::nn::Module& model);
  // Writes the averaged values into `model` (same structure as at construction).
  void copy_to(torch::nn::Module& model) const;

  std::int64_t updates() const { return updates_; }
  double last_decay() const { return last_decay_; }
  // Named tensors for checkpoints ("ema." prefix is the caller's business).
  const std::vector<std::pair<std::string, torch::Tensor>>& values() const { return values_; }
  void set_state(std::int64_t updates, double last_decay,
                 const std::vector<std::pair<std::string, torch::Tensor>>& values);

 private:
  EmaConfig config_;
  std::vector<std::pair<std::string, torch::Tensor>> values_;
  std::vector<bool> averaged_;  // requires_grad at construction
  std::int64_t updates_ = 0;
  double last_decay_ = 0;
};

}  // namespace gendp::train
