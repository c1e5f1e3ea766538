#pragma once
// DINOv2 parameters, read from a Hugging Face `model.safetensors` (Dinov2Model /
// Dinov2WithRegistersModel state dict, names and shapes exactly as published) into
// persistent arena buffers, converted to float32 at load (F32, BF16 and F16 files).
//
// Tensors (D = dim, G = pos_grid, P = patch, R = registers, Hm = MLP hidden, per block i):
//   embeddings.cls_token                             [1, 1, D]
//   embeddings.mask_token                            [1, D]   (checked, unused: inference)
//   embeddings.register_tokens                       [1, R, D] (R > 0 only)
//   embeddings.position_embeddings                   [1, 1 + G·G, D]
//   embeddings.patch_embeddings.projection.weight    [D, 3, P, P]   .bias [D]
//   encoder.layer.i.norm1.weight / .bias             [D]
//   encoder.layer.i.attention.attention.{query,key,value}.weight [D, D]  .bias [D]
//   encoder.layer.i.attention.output.dense.weight    [D, D]   .bias [D]
//   encoder.layer.i.layer_scale1.lambda1             [D]
//   encoder.layer.i.norm2.weight / .bias             [D]
//   encoder.layer.i.mlp.fc1.weight [Hm, D] .bias [Hm], mlp.fc2.weight [D, Hm] .bias [D]
//     (SwiGLU: mlp.weights_in.weight [2·Hm, D] .bias [2·Hm], mlp.weights_out.weight
//      [D, Hm] .bias [D])
//   encoder.layer.i.layer_scale2.lambda1             [D]
//   layernorm.weight / .bias                         [D]
// The file must hold exactly these names (no more, no fewer). Every failure is an
// InitError naming the file and the tensor.
//
// At load, query/key/value are fused into one (3D × D) matrix [q; k; v] (the layout
// kernels/attention.h documents) with the attention scale d^-0.5 folded into the q rows
// and bias (exact for the published head size d = 64: the scale is 1/8).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/arena.h"
#include "core/arena_plan.h"
#include "core/dinov2_config.h"
#include "core/safetensors.h"

namespace gendp {

struct Dinov2TensorSpec {
  std::string name;
  std::vector<std::int64_t> shape;
};

// Every tensor a checkpoint of this architecture holds, in a fixed order.
std::vector<Dinov2TensorSpec> dinov2_tensor_specs(const Dinov2Arch& arch);

// Checks names, dtypes (F32, BF16 or F16) and shapes; InitError naming the tensor.
// `expected_repo` (e.g. "facebook/dinov2-small") is named in shape errors.
void check_dinov2_tensors(const SafetensorsFile& file, const Dinov2Arch& arch,
                          const std::string& expected_repo);

// Opens a weight file; a missing file is an InitError that says which Hugging Face repo
// and file to download and where to put it.
SafetensorsFile open_dinov2_weights(const std::string& path, const std::string& hf_repo);

struct Dinov2BlockParams {
  const float *norm1_w, *norm1_b;
  const float *qkv_w, *qkv_b;  // fused [q · d^-0.5; k; v]
  const float *proj_w, *proj_b;
  const float* ls1;
  const float *norm2_w, *norm2_b;
  const float *fc1_w, *fc1_b;  // GELU fc1 [Hm × D], or SwiGLU weights_in [2Hm × D]
  const float *fc2_w, *fc2_b;  // [D × Hm]
  const float* ls2;
};

struct Dinov2Params {
  const float *patch_w, *patch_b;  // [D × 3·P·P] (im2col order c, ky, kx), [D]
  const float* cls;                // [D]
  const float* registers;          // [R × D] (nullptr when R == 0)
  const float *ln_w, *ln_b;
  std::vector<Dinov2BlockParams> blocks;
};

// The persistent arena buffers of every parameter the forward reads.
class Dinov2WeightBuffers {
 public:
  Dinov2WeightBuffers(const Dinov2Arch& arch, ArenaPlan& plan);

  // Validates the file (check_dinov2_tensors) and converts every tensor into the arena;
  // the raw position embedding ((1 + G·G) × D floats) goes to pos_raw.
  void load(const SafetensorsFile& file, const std::string& expected_repo, const Arena& arena,
            std::span<float> pos_raw) const;
  Dinov2Params params(const Arena& arena) const;
  std::size_t pos_raw_floats() const;

 private:
  struct Block {
    BufferHandle norm1_w, norm1_b, qkv_w, qkv_b, proj_w, proj_b, ls1, norm2_w, norm2_b, fc1_w,
        fc1_b, fc2_w, fc2_b, ls2;
  };
  Dinov2Arch arch_;
  BufferHandle patch_w_, patch_b_, cls_, registers_, ln_w_, ln_b_;
  std::vector<Block> blocks_;
};

}  // namespace gendp
