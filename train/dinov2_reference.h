#pragma once
// A libtorch DINOv2 (Hugging Face Dinov2Model / Dinov2WithRegistersModel forward), written
// from the architecture's description in torch ops, and random weights in the published
// safetensors layout: the reference the C++ backbone (core/dinov2_backbone.h) is checked
// against in tests/torch/dinov2_parity_test.cpp.
//
//   embeddings  conv2d(pixels, W, b, stride 14) -> (N, D) patches; [CLS; patches] + pos,
//               where pos = [pos_0; F.interpolate(pos_1.. as (1, D, 37, 37), size=(gh, gw),
//               bicubic, align_corners=False[, antialias])]; registers inserted after CLS
//   block       x = x + ls1 · attn(layer_norm(x)); x = x + ls2 · mlp(layer_norm(x))
//               attn: softmax(q k^T · d^-0.5) v per head, then the output dense layer
//               mlp: fc2(gelu(fc1(x))) (exact erf), or SwiGLU weights_out(silu(a) · b)
//   output      layer_norm(x)[1 + R:], (gh · gw, D)
#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/dinov2_config.h"
#include "core/safetensors.h"

namespace gendp::train {

using Dinov2StateDict = std::map<std::string, torch::Tensor>;

// Random float32 weights of every tensor dinov2_tensor_specs(arch) lists, scaled so that
// activations stay O(1) through the blocks (uniform ±1/sqrt(fan_in) matrices, LayerNorm
// gains near 1, LayerScale in [0.1, 1), O(1) embeddings).
Dinov2StateDict random_dinov2_weights(const Dinov2Arch& arch, std::uint64_t seed);

// The safetensors file image of a state dict, every tensor stored as `dtype` (F32, BF16 or
// F16).
std::vector<std::byte> serialize_dinov2_weights(const Dinov2StateDict& weights,
                                                Dtype dtype = Dtype::kF32);

// The state dict as the file stores it, read back as float32 (rounded through `dtype`).
Dinov2StateDict round_dinov2_weights(const Dinov2StateDict& weights, Dtype dtype);

// pixels (1, 3, 14·gh, 14·gw) float -> (gh·gw, D) final-LayerNorm patch tokens.
torch::Tensor dinov2_reference_forward(const Dinov2StateDict& w, const Dinov2Arch& arch,
                                       PosEmbedInterpolation interpolation,
                                       const torch::Tensor& pixels);

// GenDP preprocessing in torch ops: rgb (H, W, 3) uint8 -> F.interpolate bilinear,
// align_corners=False, antialias=True to (input_h, input_w) [-> floor(v + 0.5) clamped to
// [0, 255]] -> / 255 -> (x - mean) / std; (1, 3, input_h, input_w).
torch::Tensor dinov2_reference_preprocess(const torch::Tensor& rgb_hwc_u8, int input_h, int input_w,
                                          bool round_to_u8, bool antialias = true);

}  // namespace gendp::train
