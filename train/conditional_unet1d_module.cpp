#include "train/conditional_unet1d_module.h"

#include <cmath>

namespace gendp::train {

namespace nn = torch::nn;

torch::Tensor SinusoidalPosEmbImpl::forward(torch::Tensor t) {
  const int half = dim_ / 2;
  const double scale = std::log(10000.0) / (half - 1);
  auto freq = torch::exp(torch::arange(half, torch::kFloat) * -static_cast<float>(scale));
  auto arg = t.to(torch::kFloat).unsqueeze(1) * freq.unsqueeze(0);
  return torch::cat({arg.sin(), arg.cos()}, -1);
}

Conv1dBlockImpl::Conv1dBlockImpl(int in, int out, int kernel, int groups) {
  block = register_module(
      "block", nn::Sequential(nn::Conv1d(nn::Conv1dOptions(in, out, kernel).padding(kernel / 2)),
                              nn::GroupNorm(nn::GroupNormOptions(groups, out)), nn::Mish()));
}

ConditionalResidualBlock1DImpl::ConditionalResidualBlock1DImpl(int in, int out, int cond_dim,
                                                               int kernel, int groups,
                                                               bool predict_scale)
    : out_(out), predict_scale_(predict_scale) {
  b0_ = Conv1dBlock(in, out, kernel, groups);
  b1_ = Conv1dBlock(out, out, kernel, groups);
  blocks = register_module("blocks", nn::ModuleList(b0_, b1_));
  cond_encoder = register_module(
      "cond_encoder",
      nn::Sequential(nn::Mish(), nn::Linear(cond_dim, predict_scale ? 2 * out : out)));
  if (in != out) {
    residual_conv = register_module("residual_conv", nn::Conv1d(nn::Conv1dOptions(in, out, 1)));
  }
}

torch::Tensor ConditionalResidualBlock1DImpl::forward(torch::Tensor x, torch::Tensor cond) {
  auto out = b0_->forward(x);
  auto embed = cond_encoder->forward(cond).unsqueeze(2);  // (B, C or 2C, 1)
  if (predict_scale_) {
    auto scale = embed.narrow(1, 0, out_);
    auto bias = embed.narrow(1, out_, out_);
    out = scale * out + bias;
  } else {
    out = out + embed;
  }
  out = b1_->forward(out);
  return out + (residual_conv ? residual_conv->forward(x) : x);
}

Downsample1dImpl::Downsample1dImpl(int dim) {
  conv = register_module("conv", nn::Conv1d(nn::Conv1dOptions(dim, dim, 3).stride(2).padding(1)));
}

Upsample1dImpl::Upsample1dImpl(int dim) {
  conv = register_module(
      "conv", nn::ConvTranspose1d(nn::ConvTranspose1dOptions(dim, dim, 4).stride(2).padding(1)));
}

ConditionalUnet1DImpl::ConditionalUnet1DImpl(const PolicyConfig& c) {
  const auto& u = c.unet;
  const int d = u.step_embed_dim, k = u.kernel_size, g = u.n_groups;
  const bool ps = u.cond_predict_scale;
  const int cond = c.cond_dim();
  diffusion_step_encoder = register_module(
      "diffusion_step_encoder",
      nn::Sequential(SinusoidalPosEmb(d), nn::Linear(d, 4 * d), nn::Mish(), nn::Linear(4 * d, d)));
  std::vector<int> all{c.action_dim()};
  all.insert(all.end(), u.down_dims.begin(), u.down_dims.end());
  const int levels = static_cast<int>(u.down_dims.size());

  down_modules = register_module("down_modules", nn::ModuleList());
  for (int i = 0; i < levels; ++i) {
    Level l;
    l.r0 = ConditionalResidualBlock1D(all[i], all[i + 1], cond, k, g, ps);
    l.r1 = ConditionalResidualBlock1D(all[i + 1], all[i + 1], cond, k, g, ps);
    nn::ModuleList entry(l.r0, l.r1);
    if (i < levels - 1) {
      Downsample1d down(all[i + 1]);
      entry->push_back(down);
      l.resample = nn::AnyModule(down);
    } else {
      entry->push_back(nn::Identity());
    }
    down_modules->push_back(entry);
    down_.push_back(std::move(l));
  }
  mid_modules = register_module("mid_modules", nn::ModuleList());
  for (int j = 0; j < 2; ++j) {
    mid_.push_back(ConditionalResidualBlock1D(all.back(), all.back(), cond, k, g, ps));
    mid_modules->push_back(mid_.back());
  }
  up_modules = register_module("up_modules", nn::ModuleList());
  for (int uix = 0; uix < levels - 1; ++uix) {
    const int i = levels - 1 - uix;
    Level l;
    l.r0 = ConditionalResidualBlock1D(2 * all[i + 1], all[i], cond, k, g, ps);
    l.r1 = ConditionalResidualBlock1D(all[i], all[i], cond, k, g, ps);
    Upsample1d up(all[i]);
    l.resample = nn::AnyModule(up);
    up_modules->push_back(nn::ModuleList(l.r0, l.r1, up));
    up_.push_back(std::move(l));
  }
  final_conv = register_module(
      "final_conv",
      nn::Sequential(Conv1dBlock(u.down_dims.front(), u.down_dims.front(), k, g),
                     nn::Conv1d(nn::Conv1dOptions(u.down_dims.front(), c.action_dim(), 1))));
}

torch::Tensor ConditionalUnet1DImpl::forward(torch::Tensor sample, torch::Tensor timesteps,
                                             torch::Tensor global_cond) {
  auto x = sample.permute({0, 2, 1});  // (B, action_dim, horizon)
  auto t = timesteps.expand({sample.size(0)});
  auto cond = torch::cat({diffusion_step_encoder->forward(t), global_cond}, -1);
  std::vector<torch::Tensor> h;
  for (auto& l : down_) {
    x = l.r0->forward(x, cond);
    x = l.r1->forward(x, cond);
    h.push_back(x);
    if (!l.resample.is_empty()) x = l.resample.forward(x);
  }
  for (auto& m : mid_) x = m->forward(x, cond);
  for (auto& l : up_) {
    x = torch::cat({x, h.back()}, 1);
    h.pop_back();
    x = l.r0->forward(x, cond);
    x = l.r1->forward(x, cond);
    x = l.resample.forward(x);
  }
  x = final_conv->forward(x);
  return x.permute({0, 2, 1});
}

}  // namespace gendp::train
