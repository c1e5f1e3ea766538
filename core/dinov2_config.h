#pragma once
// DINOv2 backbone configuration: which published model (ViT-S/B/L/G 14, with or without
// the 4 register tokens), where its weights are, and how many threads run it.
//
// The architectures are those of the Hugging Face `facebook/dinov2-*` and
// `facebook/dinov2-with-registers-*` config.json files: patch 14, 37 × 37 trained
// position grid (518 px), LayerNorm eps 1e-6, exact-erf GELU MLP with ratio 4 (SwiGLU for
// giant: hidden (int(4D · 2/3) + 7) / 8 · 8), LayerScale, qkv bias.
//
//   size    D     depth  heads  MLP hidden
//   small   384   12     6      1536
//   base    768   12     12     3072
//   large   1024  24     16     4096
//   giant   1536  40     24     4096 (SwiGLU, weights_in 2·4096 × 1536)
#include <optional>
#include <string>

namespace gendp {

enum class Dinov2Size { kSmall, kBase, kLarge, kGiant };

// "small", "base", "large", "giant".
const char* dinov2_size_name(Dinov2Size size);
// false if the name is none of the above.
bool dinov2_size_from_name(const std::string& name, Dinov2Size& out);

struct Dinov2Arch {
  int dim = 0;
  int depth = 0;
  int heads = 0;
  int mlp_hidden = 0;   // fc1 outputs (GELU MLP) or the SwiGLU hidden width
  bool swiglu = false;  // giant: mlp.weights_in (2·hidden × D) / mlp.weights_out
  int registers = 0;    // 0 or 4 (embeddings.register_tokens)
  int patch = 14;
  int pos_grid = 37;  // the trained position grid is pos_grid × pos_grid (+ CLS)
  float ln_eps = 1e-6f;

  int head_dim() const { return heads > 0 ? dim / heads : 0; }
  // Throws InitError naming the field ("dinov2 arch: dim 64 is not a multiple of heads 5").
  void validate() const;
};

// The published architecture of a size (registers adds the 4 register tokens).
Dinov2Arch dinov2_arch(Dinov2Size size, bool registers);

// How the 37 × 37 position embedding is resampled to the patch grid (done once at init).
//   kBicubic            torch bicubic, A = -0.75, align_corners=False, explicit size:
//                       Hugging Face Dinov2Model (facebook/dinov2-*)
//   kBicubicAntialias   torch bicubic with antialias=True (Keys a = -0.5, widened window
//                       when shrinking): Hugging Face Dinov2WithRegistersModel and the
//                       original DINOv2 `_reg` hub models
//   kBicubicOffset      torch bicubic with scale_factor = (n + 0.1) / 37 (the original DINOv2
//                       hub models without registers, interpolate_offset = 0.1)
enum class PosEmbedInterpolation { kBicubic, kBicubicAntialias, kBicubicOffset };

struct Dinov2Config {
  Dinov2Size size = Dinov2Size::kSmall;
  bool registers = false;
  // model.safetensors of the matching Hugging Face repo; empty: default_weights_path().
  std::string weights;
  int threads = 1;  // the executor the caller builds for the backbone (>= 1)
  // Default: what the Hugging Face model class of this checkpoint does.
  std::optional<PosEmbedInterpolation> pos_interpolation;
  // Round the resized image to uint8 before scaling to [0, 1], as GenDP's preprocessing
  // does (torchvision Resize on a PIL image returns a uint8 image). false: keep floats
  // (torchvision Resize on a float tensor).
  bool round_resized_to_u8 = true;
  // Tests and benchmarks only: an architecture other than the published ones.
  std::optional<Dinov2Arch> custom_arch;

  Dinov2Arch arch() const;
  PosEmbedInterpolation interpolation() const;
  std::string weights_path() const;
  // Throws InitError naming the field.
  void validate() const;
};

// "facebook/dinov2-small", "facebook/dinov2-with-registers-large", ...
std::string dinov2_hf_repo(Dinov2Size size, bool registers);
// "models/facebook/dinov2-small/model.safetensors" (relative to the working directory).
std::string dinov2_default_weights_path(Dinov2Size size, bool registers);
// "dinov2-vits14", "dinov2-vitl14-reg", ...
std::string dinov2_model_label(Dinov2Size size, bool registers);

// Patch grid and network input size for a view.
struct Dinov2Grid {
  int grid_h = 0, grid_w = 0;    // patches
  int input_h = 0, input_w = 0;  // grid · patch pixels the image is resized to
  int tokens(int registers) const { return 1 + registers + grid_h * grid_w; }
};
// grid_h, grid_w > 0; InitError otherwise.
Dinov2Grid dinov2_grid(int grid_h, int grid_w, int patch = 14);

}  // namespace gendp
