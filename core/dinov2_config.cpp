#include "core/dinov2_config.h"

#include <string>

#include "core/init_error.h"

namespace gendp {

const char* dinov2_size_name(Dinov2Size size) {
  switch (size) {
    case Dinov2Size::kSmall:
      return "small";
    case Dinov2Size::kBase:
      return "base";
    case Dinov2Size::kLarge:
      return "large";
    case Dinov2Size::kGiant:
      return "giant";
  }
  return "?";
}

bool dinov2_size_from_name(const std::string& name, Dinov2Size& out) {
  for (Dinov2Size s :
       {Dinov2Size::kSmall, Dinov2Size::kBase, Dinov2Size::kLarge, Dinov2Size::kGiant}) {
    if (name == dinov2_size_name(s)) {
      out = s;
      return true;
    }
  }
  return false;
}

void Dinov2Arch::validate() const {
  auto fail = [](const std::string& m) { throw InitError("dinov2 arch: " + m); };
  if (dim <= 0) fail("dim must be > 0, got " + std::to_string(dim));
  if (depth <= 0) fail("depth must be > 0, got " + std::to_string(depth));
  if (heads <= 0) fail("heads must be > 0, got " + std::to_string(heads));
  if (dim % heads != 0) {
    fail("dim " + std::to_string(dim) + " is not a multiple of heads " + std::to_string(heads));
  }
  if (mlp_hidden <= 0) fail("mlp_hidden must be > 0, got " + std::to_string(mlp_hidden));
  if (registers < 0) fail("registers must be >= 0, got " + std::to_string(registers));
  if (patch <= 0) fail("patch must be > 0, got " + std::to_string(patch));
  if (pos_grid <= 0) fail("pos_grid must be > 0, got " + std::to_string(pos_grid));
  if (!(ln_eps > 0.0f)) fail("ln_eps must be > 0");
}

Dinov2Arch dinov2_arch(Dinov2Size size, bool registers) {
  Dinov2Arch a;
  switch (size) {
    case Dinov2Size::kSmall:
      a.dim = 384, a.depth = 12, a.heads = 6;
      break;
    case Dinov2Size::kBase:
      a.dim = 768, a.depth = 12, a.heads = 12;
      break;
    case Dinov2Size::kLarge:
      a.dim = 1024, a.depth = 24, a.heads = 16;
      break;
    case Dinov2Size::kGiant:
      a.dim = 1536, a.depth = 40, a.heads = 24;
      break;
  }
  a.mlp_hidden = 4 * a.dim;
  if (size == Dinov2Size::kGiant) {
    // Hugging Face Dinov2SwiGLUFFN: (int(hidden · 2 / 3) + 7) // 8 · 8.
    a.swiglu = true;
    a.mlp_hidden = (a.mlp_hidden * 2 / 3 + 7) / 8 * 8;
  }
  a.registers = registers ? 4 : 0;
  return a;
}

Dinov2Arch Dinov2Config::arch() const {
  return custom_arch ? *custom_arch : dinov2_arch(size, registers);
}

PosEmbedInterpolation Dinov2Config::interpolation() const {
  if (pos_interpolation) return *pos_interpolation;
  return arch().registers > 0 ? PosEmbedInterpolation::kBicubicAntialias
                              : PosEmbedInterpolation::kBicubic;
}

std::string Dinov2Config::weights_path() const {
  return weights.empty() ? dinov2_default_weights_path(size, registers) : weights;
}

void Dinov2Config::validate() const {
  if (threads < 1) {
    throw InitError("dinov2 config: threads must be >= 1, got " + std::to_string(threads));
  }
  arch().validate();
}

std::string dinov2_hf_repo(Dinov2Size size, bool registers) {
  return std::string(registers ? "facebook/dinov2-with-registers-" : "facebook/dinov2-") +
         dinov2_size_name(size);
}

std::string dinov2_default_weights_path(Dinov2Size size, bool registers) {
  return "models/" + dinov2_hf_repo(size, registers) + "/model.safetensors";
}

std::string dinov2_model_label(Dinov2Size size, bool registers) {
  static const char* const kShort[] = {"s", "b", "l", "g"};
  return std::string("dinov2-vit") + kShort[static_cast<int>(size)] + "14" +
         (registers ? "-reg" : "");
}

Dinov2Grid dinov2_grid(int grid_h, int grid_w, int patch) {
  if (grid_h <= 0 || grid_w <= 0) {
    throw InitError("dinov2: patch grid must be positive, got " + std::to_string(grid_h) + " x " +
                    std::to_string(grid_w));
  }
  if (patch <= 0) throw InitError("dinov2: patch must be > 0");
  return {grid_h, grid_w, grid_h * patch, grid_w * patch};
}

}  // namespace gendp
