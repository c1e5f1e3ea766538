#include "train/ema.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gendp::train {

double ema_decay(const EmaConfig& c, std::int64_t update_index) {
  const std::int64_t s = std::max<std::int64_t>(0, update_index - c.update_after_step - 1);
  if (s <= 0) return 0.0;
  const double value = 1.0 - std::pow(1.0 + static_cast<double>(s) / c.inv_gamma, -c.power);
  return std::clamp(value, c.min_decay, c.max_decay);
}

namespace {

std::vector<std::pair<std::string, torch::Tensor>> named_state(const torch::nn::Module& m) {
  std::vector<std::pair<std::string, torch::Tensor>> out;
  for (const auto& p : m.named_parameters(/*recurse=*/true)) out.emplace_back(p.key(), p.value());
  for (const auto& b : m.named_buffers(/*recurse=*/true)) out.emplace_back(b.key(), b.value());
  return out;
}

}  // namespace

ParameterEma::ParameterEma(const torch::nn::Module& model, EmaConfig config) : config_(config) {
  torch::NoGradGuard no_grad;
  for (const auto& [name, t] : named_state(model)) {
    values_.emplace_back(name, t.detach().clone());
    averaged_.push_back(t.requires_grad());
  }
}

void ParameterEma::update(const torch::nn::Module& model) {
  torch::NoGradGuard no_grad;
  const double decay = ema_decay(config_, updates_);
  const auto current = named_state(model);
  if (current.size() != values_.size()) {
    throw std::logic_error("EMA: the model's parameter list changed since construction");
  }
  for (std::size_t i = 0; i < values_.size(); ++i) {
    const torch::Tensor& src = current[i].second;
    torch::Tensor& dst = values_[i].second;
    if (averaged_[i]) {
      dst.mul_(decay).add_(src.detach(), 1.0 - decay);
    } else {
      dst.copy_(src.detach());
    }
  }
  last_decay_ = decay;
  ++updates_;
}

void ParameterEma::copy_to(torch::nn::Module& model) const {
  torch::NoGradGuard no_grad;
  const auto target = named_state(model);
  if (target.size() != values_.size()) {
    throw std::logic_error("EMA: target model has a different parameter list");
  }
  for (std::size_t i = 0; i < values_.size(); ++i) {
    if (target[i].first != values_[i].first) {
      throw std::logic_error("EMA: parameter '" + target[i].first + "' where '" + values_[i].first +
                             "' was expected");
    }
    // named_state returns tensors sharing storage with the module: copy in place.
    torch::Tensor t = target[i].second;
    t.copy_(values_[i].second);
  }
}

void ParameterEma::set_state(std::int64_t updates, double last_decay,
                             const std::vector<std::pair<std::string, torch::Tensor>>& values) {
  if (values.size() != values_.size()) {
    throw std::runtime_error("EMA state: " + std::to_string(values.size()) + " tensors, expected " +
                             std::to_string(values_.size()));
  }
  torch::NoGradGuard no_grad;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i].first != values_[i].first ||
        !values[i].second.sizes().equals(values_[i].second.sizes())) {
      throw std::runtime_error("EMA state: tensor '" + values[i].first + "' does not match '" +
                               values_[i].first + "'");
    }
    values_[i].second.copy_(values[i].second);
  }
  updates_ = updates;
  last_decay_ = last_decay;
}

}  // namespace gendp::train
