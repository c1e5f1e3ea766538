#pragma once
// Random policy weights, normaliser statistics and field frames for the policy tests.
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "core/normalizer.h"
#include "core/policy_config.h"
#include "core/policy_weights.h"

namespace gendp::test {

// PyTorch-like scales: weights uniform in ±1/sqrt(fan_in), biases ±0.1, GroupNorm gains
// 1 ± 0.2 (so the affine parameters matter in the checks).
inline std::map<std::string, std::vector<float>> random_policy_tensors(const PolicyConfig& c,
                                                                       std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::map<std::string, std::vector<float>> out;
  for (const auto& s : policy_tensor_specs(c)) {
    std::size_t n = 1, fan_in = 1;
    for (std::size_t i = 0; i < s.shape.size(); ++i) {
      n *= static_cast<std::size_t>(s.shape[i]);
      if (i > 0) fan_in *= static_cast<std::size_t>(s.shape[i]);
    }
    const bool gain = s.name.size() > 14 && s.name.ends_with("block.1.weight");
    const float scale = s.shape.size() > 1 ? 1.0f / std::sqrt(static_cast<float>(fan_in)) : 0.1f;
    std::vector<float> v(n);
    for (auto& x : v) x = gain ? 1.0f + 0.2f * u(rng) : scale * u(rng);
    out[s.name] = std::move(v);
  }
  return out;
}

// A policy small enough for tests that train it or roll it out: PointNet++ with SA1
// `sa1_points` centroids of radius `radius` (SA2 8 of 2 x radius), a 2-level U-Net (32, 64),
// DDIM-8.
inline PolicyConfig tiny_policy_config(int num_points, int in_channels, int sa1_points,
                                       float radius) {
  PolicyConfig c;
  c.encoder.num_points = num_points;
  c.encoder.in_channels = in_channels;
  c.encoder.sa1 = {sa1_points, radius, 8, {16, 16}};
  c.encoder.sa2 = {8, 2 * radius, 8, {16, 32}};
  c.encoder.sa3_mlp = {32, 32};
  c.encoder.head_hidden = 32;
  c.encoder.out_dim = 16;
  c.unet.down_dims = {32, 64};
  c.unet.n_groups = 4;
  c.unet.step_embed_dim = 32;
  c.diffusion.sampler = SamplerKind::kDdim;
  c.diffusion.num_inference_steps = 8;
  return c;
}

// The runtime tests' small config: the cpu preset's structure with small sizes (N 300).
inline PolicyConfig small_policy_config() {
  PolicyConfig c = PolicyConfig::cpu();
  c.encoder.num_points = 300;
  c.encoder.sa1 = {64, 0.05f, 8, {16, 32}};
  c.encoder.sa2 = {16, 0.1f, 8, {32, 32}};
  c.encoder.sa3_mlp = {64, 64};
  c.encoder.head_hidden = 64;
  c.encoder.out_dim = 32;
  c.unet.down_dims = {32, 64};
  c.unet.step_embed_dim = 16;
  c.diffusion.sampler = SamplerKind::kDdim;
  c.diffusion.num_inference_steps = 4;
  return c;
}

inline MinMaxNormalizer test_action_normalizer(const PolicyConfig& c) {
  std::vector<float> lo, hi;
  for (int d = 0; d < c.action_dim(); ++d) {
    lo.push_back(-0.5f - 0.05f * static_cast<float>(d));
    hi.push_back(0.4f + 0.1f * static_cast<float>(d));
  }
  return MinMaxNormalizer(lo, hi);
}

// One field frame (in_channels × num_points, channel-major): xyz in a 0.3 m cube around
// (0, 0.1, 0.2), semantic channels in [0, 1].
inline std::vector<float> random_field(const PolicyConfig& c, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> xyz(-0.15f, 0.15f), sem(0.0f, 1.0f);
  const auto n = static_cast<std::size_t>(c.encoder.num_points);
  std::vector<float> f(static_cast<std::size_t>(c.encoder.in_channels) * n);
  const float centre[3] = {0.0f, 0.1f, 0.2f};
  for (std::size_t ch = 0; ch < static_cast<std::size_t>(c.encoder.in_channels); ++ch) {
    for (std::size_t i = 0; i < n; ++i) {
      f[ch * n + i] = ch < 3 ? centre[ch] + xyz(rng) : sem(rng);
    }
  }
  return f;
}

inline std::string write_random_policy(const PolicyConfig& c, const std::string& path,
                                       std::uint32_t seed) {
  write_policy_weights(path, c, test_action_normalizer(c), random_policy_tensors(c, seed));
  return path;
}

}  // namespace gendp::test
