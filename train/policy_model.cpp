#include "train/policy_model.h"

#include <stdexcept>
#include <vector>

#include "kernels/diffusion_schedule.h"

namespace gendp::train {

PolicyNetImpl::PolicyNetImpl(const PolicyConfig& config) : config_(config) {
  config_.validate();
  obs_encoder = register_module("obs_encoder", PointNet2Encoder(config_.encoder));
  model = register_module("model", ConditionalUnet1D(config_));
}

torch::Tensor PolicyNetImpl::encode(const torch::Tensor& fields, const torch::Tensor& privileged) {
  const auto B = fields.size(0), T = fields.size(1);
  auto flat = fields.reshape({B * T, fields.size(2), fields.size(3)});
  auto features = obs_encoder->forward(flat).reshape({B, -1});
  const int p = config_.privileged_dim();
  if (p == 0) return features;
  if (!privileged.defined() || privileged.dim() != 2 || privileged.size(0) != B ||
      privileged.size(1) != p) {
    throw std::invalid_argument("PolicyNet::encode: privileged must be (B, " + std::to_string(p) +
                                ")");
  }
  return torch::cat({features, privileged.to(torch::kFloat)}, 1);
}

torch::Tensor PolicyNetImpl::predict_noise(const torch::Tensor& sample, const torch::Tensor& t,
                                           const torch::Tensor& global_cond) {
  return model->forward(sample, t, global_cond);
}

torch::Tensor alphas_cumprod_tensor(int T) {
  std::vector<double> betas(static_cast<std::size_t>(T)), alphas(betas.size()), ac(betas.size());
  if (!kernels::make_schedule({}, betas, alphas, ac)) {
    throw std::invalid_argument("alphas_cumprod_tensor: bad T " + std::to_string(T));
  }
  return torch::from_blob(ac.data(), {T}, torch::kDouble).clone();
}

torch::Tensor add_noise(const torch::Tensor& ac, const torch::Tensor& x0,
                        const torch::Tensor& noise, const torch::Tensor& t) {
  auto a = ac.to(torch::kFloat).index_select(0, t);
  auto s1 = a.sqrt().view({-1, 1, 1});
  auto s2 = (1 - a).sqrt().view({-1, 1, 1});
  return s1 * x0 + s2 * noise;
}

torch::Tensor noise_prediction_loss(PolicyNet& net, const torch::Tensor& fields,
                                    const torch::Tensor& actions, const torch::Tensor& noise,
                                    const torch::Tensor& t, const torch::Tensor& privileged) {
  const auto ac = alphas_cumprod_tensor(net->config().diffusion.num_train_timesteps);
  auto cond = net->encode(fields, privileged);
  auto noisy = add_noise(ac, actions, noise, t);
  auto pred = net->predict_noise(noisy, t, cond);
  return torch::mse_loss(pred, noise);
}

torch::Tensor sample_actions(PolicyNet& net, const torch::Tensor& global_cond,
                             const torch::Tensor& x_t, const std::vector<torch::Tensor>& noise) {
  const PolicyConfig& c = net->config();
  const int T = c.diffusion.num_train_timesteps, K = c.diffusion.num_inference_steps;
  const auto ac = alphas_cumprod_tensor(T);
  const auto* a = ac.data_ptr<double>();
  const int ratio = T / K;
  auto x = x_t.to(torch::kDouble);
  for (int s = 0; s < K; ++s) {
    const int t = (K - 1 - s) * ratio;  // diffusers "leading" spacing, offset 0
    const int prev = t - ratio;
    const double ab_t = a[t], ab_p = prev >= 0 ? a[prev] : 1.0;
    auto eps =
        net->predict_noise(x.to(torch::kFloat), torch::full({1}, t, torch::kLong), global_cond)
            .to(torch::kDouble);
    auto x0 = (x - std::sqrt(1 - ab_t) * eps) / std::sqrt(ab_t);
    if (c.diffusion.clip_sample) x0 = x0.clamp(-1.0, 1.0);
    if (c.diffusion.sampler == SamplerKind::kDdim) {
      x = std::sqrt(ab_p) * x0 + std::sqrt(1 - ab_p) * eps;
    } else {
      const double alpha = ab_t / ab_p, beta = 1 - alpha;
      x = std::sqrt(ab_p) * beta / (1 - ab_t) * x0 + std::sqrt(alpha) * (1 - ab_p) / (1 - ab_t) * x;
      if (t > 0) {
        const double var = std::max((1 - ab_p) / (1 - ab_t) * beta, 1e-20);
        x = x + std::sqrt(var) * noise.at(static_cast<std::size_t>(s)).to(torch::kDouble);
      }
    }
  }
  return x.to(torch::kFloat);
}

}  // namespace gendp::train
