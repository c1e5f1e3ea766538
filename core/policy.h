#pragma once
// The GenDP policy step as a static runtime (spec §4-§5).
//
//   PolicyModel  immutable: config, weights (core/policy_weights.h), the bound encoder and
//                U-Net, the diffusion schedule and every per-step scheduler plan.
//   PolicyData   mutable: one arena planned at init (encoder workspaces, global condition,
//                U-Net activations, trajectory, noise) plus the step's outputs.
//   policy_step  fields of n_obs_steps frames (oldest first) + a noise seed -> the
//                horizon-step action chunk and the n_action_steps to execute (from step
//                n_obs_steps - 1, as Diffusion Policy). Runs in the arena: no heap, no throw.
//
// Sampling follows diffusers: x_T ~ N(0, I); for t in leading_timesteps(T, 0, K):
// eps = unet(x_t, t, cond); x = DDPM (fixed_small, clip) or DDIM (eta 0, clip) step. Then
// the normaliser's inverse and the per-arm rot6d decoding (core/action_decoding.h).
// Noise is Philox (kernels/philox.h) so a seed gives the same actions on every platform:
//   x_T                 = normals of (seed, stream 0), element e = row-major (horizon, action_dim)
//   DDPM noise of step k = normals of (seed, stream 1 + k), same element order (k = 0 first).
// Frames are encoded in parallel (one encoder workspace per worker, up to n_obs_steps);
// results do not depend on the thread count.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/action_decoding.h"
#include "core/arena.h"
#include "core/conditional_unet1d.h"
#include "core/executor.h"
#include "core/point_encoder.h"
#include "core/policy_config.h"
#include "core/policy_weights.h"
#include "core/step_status.h"
#include "kernels/ddim_step.h"
#include "kernels/ddpm_step.h"

namespace gendp {

class PolicyModel;
class PolicyData;
StepStatus policy_step(const PolicyModel& model, PolicyData& data,
                       std::span<const float* const> frames, std::uint64_t seed, Executor& executor,
                       std::span<const float> privileged = {});
StepStatus policy_sample(const PolicyModel& model, PolicyData& data, const float* global_cond,
                         std::uint64_t seed, Executor& executor);
StepStatus policy_sample_with_noise(const PolicyModel& model, PolicyData& data,
                                    const float* global_cond, const float* noise,
                                    Executor& executor);
// Internal: the one implementation behind both (noise == nullptr: Philox from seed).
StepStatus sample_impl(const PolicyModel& model, PolicyData& data, const float* global_cond,
                       std::uint64_t seed, const float* noise, Executor& executor);

class PolicyModel {
 public:
  // Validates the config, loads and checks the weight file against it.
  static std::unique_ptr<const PolicyModel> load(const std::string& weights_path,
                                                 const PolicyConfig& config);
  PolicyModel(const PolicyConfig& config, PolicyWeights weights);
  PolicyModel(const PolicyModel&) = delete;
  PolicyModel& operator=(const PolicyModel&) = delete;

  const PolicyConfig& config() const { return config_; }
  const PolicyWeights& weights() const { return weights_; }
  const PointEncoder& encoder() const { return encoder_; }
  const ConditionalUnet1D& unet() const { return unet_; }
  std::span<const double> alphas_cumprod() const { return alphas_cumprod_; }
  std::span<const std::int32_t> timesteps() const { return timesteps_; }
  // FLOPs of one policy step (encoder × n_obs_steps + K U-Net evaluations).
  double step_flops() const;

 private:
  friend class PolicyData;
  friend StepStatus sample_impl(const PolicyModel&, PolicyData&, const float*, std::uint64_t,
                                const float*, Executor&);
  PolicyConfig config_;
  PolicyWeights weights_;
  PointEncoder encoder_;
  ConditionalUnet1D unet_;
  std::vector<double> alphas_cumprod_;
  std::vector<std::int32_t> timesteps_;
  std::vector<kernels::DdpmStepPlan> ddpm_plans_;
  std::vector<kernels::DdimStepPlan> ddim_plans_;
};

class PolicyData {
 public:
  // Plans and binds the arena for `model` (which must outlive this object).
  explicit PolicyData(const PolicyModel& model);
  PolicyData(const PolicyData&) = delete;
  PolicyData& operator=(const PolicyData&) = delete;

  const Arena& arena() const { return arena_; }
  // Valid only after a step that returned ok.
  bool has_action() const { return has_action_; }
  // The global condition: n_obs_steps × encoder.feature_dim() encoder features, then the
  // config's privileged_dim() floats of twin state (PrivilegedState).
  std::span<const float> global_cond() const { return global_cond_; }
  // The sampled chunk in normalised units, (horizon × action_dim) row-major.
  std::span<const float> normalized_chunk() const { return normalized_; }
  // The chunk in world units, (horizon × action_dim).
  std::span<const float> chunk() const { return actions_; }
  // The n_action_steps rows to execute (a view of chunk()).
  std::span<const float> execute() const;
  // Decoded chunk, (horizon × arms) ArmActions; execute_decoded() the rows to execute.
  std::span<const ArmAction> decoded() const { return decoded_; }
  std::span<const ArmAction> execute_decoded() const;

  // Lower-level entry points (parity checks; each allocation-free, executor as in step).
  // Encodes n_obs_steps frames into global_cond() and copies `privileged` (privileged_dim()
  // floats; the caller checks the count, as policy_step does) after the features.
  void encode(std::span<const float* const> frames, Executor& executor,
              std::span<const float> privileged = {});
  // eps (action_dim × horizon, channel-major) for x (same layout) at timestep t.
  void predict_noise(const float* x, float t, const float* global_cond, float* eps,
                     Executor& executor);

 private:
  friend StepStatus policy_step(const PolicyModel&, PolicyData&, std::span<const float* const>,
                                std::uint64_t, Executor&, std::span<const float>);
  friend StepStatus sample_impl(const PolicyModel&, PolicyData&, const float*, std::uint64_t,
                                const float*, Executor&);
  struct Handles {
    std::vector<PointEncoder::Plan> encoder;
    ConditionalUnet1D::Plan unet;
    BufferHandle global_cond, trajectory, unet_in, eps_cm, eps, noise, normalized, actions, decoded;
  };
  static Handles plan_buffers(const PolicyModel& model, ArenaPlan& plan);

  const PolicyModel& model_;
  ArenaPlan plan_;
  Handles handles_;  // planned before the arena is bound (member order matters)
  Arena arena_;
  std::vector<PointEncoder::FrameBuffers> encoder_buffers_;
  ConditionalUnet1D::Buffers unet_buffers_;
  std::span<float> global_cond_, trajectory_, unet_in_, eps_cm_, eps_, noise_;
  std::span<float> normalized_, actions_;
  std::span<ArmAction> decoded_;
  bool has_action_ = false;
};

// One policy step. frames: n_obs_steps pointers, each in_channels × num_points floats
// (channel-major, oldest frame first); privileged: the config's privileged_dim() floats
// (none for a published policy). Errors (no action; has_action() false):
//   kBadInput        wrong frame count, a null frame, or privileged of the wrong length
//   kNonFiniteInput  NaN/inf in a frame or in privileged, or a non-finite sampled action
StepStatus policy_step(const PolicyModel& model, PolicyData& data,
                       std::span<const float* const> frames, std::uint64_t seed, Executor& executor,
                       std::span<const float> privileged);

// The sampling part alone, from a given global condition (global_cond_dim floats).
StepStatus policy_sample(const PolicyModel& model, PolicyData& data, const float* global_cond,
                         std::uint64_t seed, Executor& executor);
// The same with caller noise instead of Philox (gendp parity): (1 + K) blocks of
// horizon × action_dim floats, block 0 = x_T, block 1 + k = the DDPM noise of step k (unused
// for DDIM; still required so one layout serves both).
StepStatus policy_sample_with_noise(const PolicyModel& model, PolicyData& data,
                                    const float* global_cond, const float* noise,
                                    Executor& executor);

}  // namespace gendp
