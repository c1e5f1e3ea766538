#pragma once
// DINOv2 ViT as a FeatureBackbone: one RGB view in, the final-LayerNorm patch tokens
// (`x_norm_patchtokens`) out as a (grid_h, grid_w, D) grid (spec §2).
//
// Per compute():
//   1. preprocess: uint8 RGB (image_h × image_w) -> resized to (grid_h·14, grid_w·14) with
//      the antialiased bilinear (triangle) filter of PIL / torchvision Resize
//      (kernels/image_resize.h; GenDP resizes a PIL image with T.Resize, whose default is
//      bilinear), optionally rounded to uint8 as PIL returns it, scaled to [0, 1] and
//      normalised with the ImageNet mean / std.
//   2. patch embedding: the 14 × 14 stride-14 conv as one GEMM over im2col rows.
//   3. tokens [CLS, registers..., patches] (Hugging Face order: registers after CLS), CLS
//      and patches plus the position embedding (registers get none). The 37 × 37 learned
//      embedding is interpolated to the grid once at init (Dinov2Config::interpolation())
//      and cached in the arena's persistent region, with the conv bias folded in.
//   4. depth pre-norm blocks: x += ls1 ⊙ attn(LN1(x)); x += ls2 ⊙ mlp(LN2(x)), LayerNorm
//      eps 1e-6, exact GELU (SwiGLU for giant).
//   5. final LayerNorm of the patch rows, written straight to the output grid.
//
// Memory: every buffer lives in one arena planned at construction for this view size:
// weights and the interpolated position table persistent; activations, the per-thread
// attention score matrices and GEMM packing scratch in the lifetime-overlaid scratch
// region. compute() allocates nothing and throws nothing.
// Threads: the row-local stages (LayerNorm, the qkv / projection / MLP GEMMs, GELU,
// residuals) are split into contiguous token ranges, attention into ranges of heads, over
// the Executor given at construction (which must outlive the backbone).
#include <memory>
#include <span>
#include <string>

#include "core/arena.h"
#include "core/arena_plan.h"
#include "core/dinov2_config.h"
#include "core/dinov2_weights.h"
#include "core/executor.h"
#include "core/feature_backbone.h"
#include "core/safetensors.h"
#include "kernels/image_resize.h"

namespace gendp {

class Dinov2Backbone final : public FeatureBackbone {
 public:
  // view: image_h, image_w and the patch grid (grid_h, grid_w; 0 means the spec default
  // H/10, W/10); view.dim is ignored. Reads cfg.weights_path().
  Dinov2Backbone(const Dinov2Config& cfg, BackboneShape view, Executor& executor);
  // With weights already parsed (tests, benchmarks).
  Dinov2Backbone(const Dinov2Config& cfg, BackboneShape view, Executor& executor,
                 const SafetensorsFile& weights);

  const char* name() const override { return name_.c_str(); }
  BackboneShape shape() const override { return shape_; }
  StepStatus compute(const BackboneInput& in, FeatureGridSpan out) override;

  // Step 1 alone: the normalised network input, (grid_h·14) × (grid_w·14) × 3 floats,
  // channel fastest, into caller memory.
  StepStatus preprocess(const ColorImageView& image, std::span<float> pixels);
  // Steps 2-5 from a network input laid out as preprocess() writes it.
  StepStatus forward_pixels(std::span<const float> pixels, FeatureGridSpan out);

  std::size_t pixel_floats() const;
  const Dinov2Arch& arch() const { return arch_; }
  const ArenaPlan& plan() const { return arena_->plan(); }

 private:
  void init(const Dinov2Config& cfg, const SafetensorsFile& weights, const std::string& repo);
  void init_position_table(std::span<float> pos_raw, PosEmbedInterpolation mode);

  Dinov2Arch arch_;
  BackboneShape shape_;
  Dinov2Grid grid_;
  Executor* exec_;
  std::string name_;
  bool round_u8_ = true;
  int parts_ = 1;
  std::size_t tokens_ = 0, gemm_floats_ = 0;

  ArenaPlan plan_;
  std::unique_ptr<Dinov2WeightBuffers> weight_buffers_;
  std::unique_ptr<Arena> arena_;
  Dinov2Params params_{};

  struct Handles {
    BufferHandle tok0, pos_patch, ry_start, ry_count, ry_w, rx_start, rx_count, rx_w;
    BufferHandle pos_raw, pos_tmp, pos_tables;
    BufferHandle src, resize_tmp, pixels, im2col, x, xn, qkv, ao, hid, thread_scratch;
  } h_;
  // Resolved at init.
  kernels::ResampleAxis axis_y_, axis_x_;
  float *tok0_ = nullptr, *pos_patch_ = nullptr, *src_ = nullptr, *resize_tmp_ = nullptr,
        *pixels_ = nullptr, *im2col_ = nullptr, *x_ = nullptr, *xn_ = nullptr, *qkv_ = nullptr,
        *ao_ = nullptr, *hid_ = nullptr, *thread_scratch_ = nullptr;
  std::size_t score_floats_ = 0, thread_floats_ = 0;
};

}  // namespace gendp
