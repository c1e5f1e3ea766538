// gendp parity {encoder,unet,sample}: evaluates one part of the policy runtime on .npy inputs
// and writes .npy outputs, to compare gendp with any PyTorch implementation of the same
// weights (the weight file's names are the authors' state_dict names, core/policy_weights.h).
//
//   gendp parity encoder --config C.yaml --weights W.safetensors --fields F.npy --out O.npy
//       F (n_obs_steps, in_channels, num_points)  ->  O (n_obs_steps, encoder feature_dim)
//   gendp parity unet ... --sample X.npy --timestep t --cond G.npy --out E.npy
//       X (horizon, action_dim), G (global_cond_dim)  ->  E (horizon, action_dim)
//   gendp parity sample ... --fields F.npy [--noise Z.npy | --seed S] --out A.npy
//       Z (1 + K, horizon, action_dim): Z[0] = x_T, Z[1 + k] = DDPM noise of step k
//       -> A (horizon, action_dim) in normalised units; --world-out W.npy the world-unit chunk
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "core/npy.h"
#include "core/policy.h"
#include "platform/policy_config_yaml.h"
#include "platform/thread_pool.h"

namespace gendp::tools {
namespace {

struct ParityArgs {
  std::string config, weights, fields, sample, cond, noise, out, world_out;
  int timestep = 0;
  std::uint64_t seed = 0;
};

void expect_shape(const NpyArray& a, const std::vector<std::int64_t>& shape,
                  const std::string& what) {
  if (a.shape != shape) {
    std::string want, got;
    for (auto d : shape) want += (want.empty() ? "" : ", ") + std::to_string(d);
    for (auto d : a.shape) got += (got.empty() ? "" : ", ") + std::to_string(d);
    throw InitError(what + ": expected shape (" + want + "), file has (" + got + ")");
  }
}

struct Runtime {
  PolicyConfig config;
  std::unique_ptr<const PolicyModel> model;
  std::unique_ptr<PolicyData> data;
  std::unique_ptr<ThreadPool> pool;
  explicit Runtime(const ParityArgs& a)
      : config(load_policy_config(a.config)),
        model(PolicyModel::load(a.weights, config)),
        data(std::make_unique<PolicyData>(*model)),
        pool(std::make_unique<ThreadPool>(config.threads)) {
    // The parity files are the published model's; twin state has no place in them.
    if (config.privileged != PrivilegedState::kNone) {
      throw InitError(a.config +
                      ": policy.privileged = " + privileged_state_name(config.privileged) +
                      ": parity compares published policies only");
    }
  }
};

std::vector<const float*> read_frames(const Runtime& r, const ParityArgs& a, NpyArray& fields) {
  fields = read_npy_f32(a.fields);
  const auto& c = r.config;
  expect_shape(fields, {c.n_obs_steps, c.encoder.in_channels, c.encoder.num_points},
               "--fields '" + a.fields + "'");
  std::vector<const float*> frames;
  const std::size_t frame = static_cast<std::size_t>(c.encoder.in_channels) *
                            static_cast<std::size_t>(c.encoder.num_points);
  for (int f = 0; f < c.n_obs_steps; ++f) {
    frames.push_back(fields.data.data() + static_cast<std::size_t>(f) * frame);
  }
  return frames;
}

void run_encoder(const ParityArgs& a) {
  Runtime r(a);
  NpyArray fields;
  const auto frames = read_frames(r, a, fields);
  for (const float* f : frames) {
    for (std::size_t i = 0; i < fields.data.size() / frames.size(); ++i) {
      if (!std::isfinite(f[i])) throw InitError("--fields '" + a.fields + "': non-finite value");
    }
  }
  r.data->encode(frames, *r.pool);
  const std::vector<std::int64_t> shape{r.config.n_obs_steps, r.config.encoder.feature_dim()};
  write_npy_f32(a.out, shape, r.data->global_cond());
}

void run_unet(const ParityArgs& a) {
  Runtime r(a);
  const auto& c = r.config;
  const NpyArray x = read_npy_f32(a.sample);
  expect_shape(x, {c.horizon, c.action_dim()}, "--sample '" + a.sample + "'");
  const NpyArray g = read_npy_f32(a.cond);
  expect_shape(g, {c.global_cond_dim()}, "--cond '" + a.cond + "'");
  if (a.timestep < 0 || a.timestep >= c.diffusion.num_train_timesteps) {
    throw InitError("--timestep " + std::to_string(a.timestep) + " outside [0, " +
                    std::to_string(c.diffusion.num_train_timesteps) + ")");
  }
  const auto H = static_cast<std::size_t>(c.horizon), D = static_cast<std::size_t>(c.action_dim());
  std::vector<float> x_cm(H * D), eps_cm(H * D), eps(H * D);
  for (std::size_t h = 0; h < H; ++h) {
    for (std::size_t d = 0; d < D; ++d) x_cm[d * H + h] = x.data[h * D + d];
  }
  r.data->predict_noise(x_cm.data(), static_cast<float>(a.timestep), g.data.data(), eps_cm.data(),
                        *r.pool);
  for (std::size_t h = 0; h < H; ++h) {
    for (std::size_t d = 0; d < D; ++d) eps[h * D + d] = eps_cm[d * H + h];
  }
  write_npy_f32(a.out, std::vector<std::int64_t>{c.horizon, c.action_dim()}, eps);
}

void run_sample(const ParityArgs& a) {
  Runtime r(a);
  const auto& c = r.config;
  NpyArray fields;
  const auto frames = read_frames(r, a, fields);
  StepStatus s;
  if (a.noise.empty()) {
    s = policy_step(*r.model, *r.data, frames, a.seed, *r.pool);
  } else {
    const NpyArray z = read_npy_f32(a.noise);
    expect_shape(z, {1 + c.diffusion.num_inference_steps, c.horizon, c.action_dim()},
                 "--noise '" + a.noise + "'");
    r.data->encode(frames, *r.pool);
    s = policy_sample_with_noise(*r.model, *r.data, r.data->global_cond().data(), z.data.data(),
                                 *r.pool);
  }
  if (!s.ok()) {
    throw std::runtime_error(std::string("policy step failed: ") + step_code_name(s.code) + " (" +
                             s.detail + ")");
  }
  const std::vector<std::int64_t> shape{c.horizon, c.action_dim()};
  write_npy_f32(a.out, shape, r.data->normalized_chunk());
  if (!a.world_out.empty()) write_npy_f32(a.world_out, shape, r.data->chunk());
}

void common_options(CLI::App* sub, ParityArgs& a) {
  sub->add_option("--config", a.config, "policy YAML (configs/policy_*.yaml)")->required();
  sub->add_option("--weights", a.weights, "policy .safetensors")->required();
  sub->add_option("--out", a.out, "output .npy")->required();
}

}  // namespace

void register_parity_command(CLI::App& app) {
  auto* parity = app.add_subcommand(
      "parity",
      "Evaluate the policy encoder, one U-Net prediction or a full sample on .npy inputs");
  parity->require_subcommand(1);
  static ParityArgs args;

  auto* enc =
      parity->add_subcommand("encoder", "fields (n_obs, C, N) -> features (n_obs, feature_dim)");
  common_options(enc, args);
  enc->add_option("--fields", args.fields, "fields .npy (n_obs_steps, C, N)")->required();
  enc->callback([] { run_encoder(args); });

  auto* unet = parity->add_subcommand("unet", "noise prediction at one timestep");
  common_options(unet, args);
  unet->add_option("--sample", args.sample, "x_t .npy (horizon, action_dim)")->required();
  unet->add_option("--timestep", args.timestep, "diffusion timestep")->required();
  unet->add_option("--cond", args.cond, "global condition .npy (global_cond_dim)")->required();
  unet->callback([] { run_unet(args); });

  auto* sample = parity->add_subcommand("sample", "a full sampling run (config's sampler, K)");
  common_options(sample, args);
  sample->add_option("--fields", args.fields, "fields .npy (n_obs_steps, C, N)")->required();
  sample->add_option("--noise", args.noise, "noise .npy (1 + K, horizon, action_dim)");
  sample->add_option("--seed", args.seed, "Philox seed when no --noise is given");
  sample->add_option("--world-out", args.world_out, "also write the world-unit chunk here");
  sample->callback([] { run_sample(args); });
}

}  // namespace gendp::tools
