#pragma once
// The policy weight file: safetensors whose tensor names are the authors' PyTorch
// state_dict names under two prefixes, so a checkpoint converts by renaming a prefix:
//   obs_encoder.  GenDP's PointNet2Encoder:  sa1.mlp_convs.0.weight [64, 6, 1, 1] (Conv2d 1×1),
//                 sa1.mlp_convs.0.bias, ..., sa3.mlp_convs.2.*, fc1.*, fc2.*
//   model.        Diffusion Policy's ConditionalUnet1D: diffusion_step_encoder.{1,3}.*,
//                 down_modules.i.{0,1}.blocks.{0,1}.block.{0,1}.* (Conv1d, GroupNorm),
//                 down_modules.i.{0,1}.cond_encoder.1.*, down_modules.i.{0,1}.residual_conv.*
//                 (when channels change), down_modules.i.2.conv.* (Downsample1d), mid_modules.*,
//                 up_modules.i.2.conv.* (Upsample1d, ConvTranspose1d), final_conv.0.block.*,
//                 final_conv.1.*
// Tensors F32, or F16 for bundled files (converted to F32 at load; other dtypes are errors).
// Metadata (string -> string):
//   gendp.format                     "gendp-policy-1"
//   gendp.policy.*                   PolicyConfig::architecture_metadata()
//   gendp.normalizer.action.min/max  comma-separated %.9g floats (exact round trip), action_dim
//   each
// Loading checks the format, that every architecture key is present and equals the
// config's (and no unknown gendp.policy.* key exists), the exact set of tensor names
// (listing every missing and unexpected one), every dtype and shape, and the normaliser
// statistics -- each failure an InitError naming the file and the key or tensor.
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/normalizer.h"
#include "core/policy_config.h"

namespace gendp {

inline constexpr const char* kPolicyFormat = "gendp-policy-1";
inline constexpr const char* kEncoderPrefix = "obs_encoder.";
inline constexpr const char* kUnetPrefix = "model.";

struct TensorSpec {
  std::string name;
  std::vector<std::int64_t> shape;
};

// Every tensor of the policy, prefixes included, in module order.
std::vector<TensorSpec> policy_tensor_specs(const PolicyConfig& config);
std::vector<TensorSpec> point_encoder_tensor_specs(const PointEncoderConfig& config);
std::vector<TensorSpec> unet_tensor_specs(const PolicyConfig& config);

// The file's metadata for this config and normaliser.
std::map<std::string, std::string, std::less<>> policy_metadata(const PolicyConfig& config,
                                                                const MinMaxNormalizer& actions);

// Immutable weights: one 64-byte-aligned float block, a name index, and the normaliser.
class PolicyWeights {
 public:
  // Reads, validates against `config` (see above) and converts.
  static PolicyWeights load(const std::string& path, const PolicyConfig& config);

  // The same from memory (benchmarks, tools): `tensors` must hold exactly the spec's names,
  // each with numel floats; InitError naming the tensor otherwise.
  static PolicyWeights from_tensors(const PolicyConfig& config, const MinMaxNormalizer& actions,
                                    const std::map<std::string, std::vector<float>>& tensors);

  // Name -> data (exactly the spec's numel). InitError naming the tensor if unknown.
  std::span<const float> tensor(std::string_view name) const;
  const float* data(std::string_view name) const { return tensor(name).data(); }
  const MinMaxNormalizer& action_normalizer() const { return normalizer_; }
  std::size_t parameter_count() const { return parameters_; }

  PolicyWeights(PolicyWeights&&) noexcept = default;
  PolicyWeights& operator=(PolicyWeights&&) noexcept = default;

 private:
  PolicyWeights() = default;
  void allocate(const std::vector<TensorSpec>& specs);
  float* place(const TensorSpec& spec, std::size_t& offset);
  std::vector<float> storage_;
  float* base_ = nullptr;
  std::map<std::string, std::pair<std::size_t, std::size_t>, std::less<>> index_;
  MinMaxNormalizer normalizer_;
  std::size_t parameters_ = 0;
};

// Writes a policy file: `tensors` maps every spec name to its values (row-major, numel
// floats). InitError naming the tensor if one is missing, extra or the wrong size.
// `extra_metadata` (keys outside "gendp.policy." and "gendp.normalizer.") travels along
// unread by the loader, e.g. the task config that made the policy ("gendp.task_config").
// half = true stores every tensor as F16 (round to nearest even): half the size, for bundled
// policies; InitError if a value does not fit F16's range.
void write_policy_weights(
    const std::string& path, const PolicyConfig& config, const MinMaxNormalizer& actions,
    const std::map<std::string, std::vector<float>>& tensors,
    const std::map<std::string, std::string, std::less<>>& extra_metadata = {}, bool half = false);

}  // namespace gendp
