#include "train/dinov2_reference.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "core/dinov2_weights.h"

namespace gendp::train {

namespace F = torch::nn::functional;

namespace {

torch::Tensor uniform(torch::IntArrayRef shape, double lo, double hi, torch::Generator& g) {
  return torch::rand(shape, g) * (hi - lo) + lo;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

torch::ScalarType torch_dtype(Dtype d) {
  switch (d) {
    case Dtype::kF32:
      return torch::kFloat32;
    case Dtype::kBF16:
      return torch::kBFloat16;
    case Dtype::kF16:
      return torch::kFloat16;
    default:
      throw std::invalid_argument("dinov2 reference: dtype must be F32, BF16 or F16");
  }
}

torch::Tensor layer_norm(const torch::Tensor& x, const Dinov2StateDict& w, const std::string& n,
                         double eps) {
  return F::layer_norm(x, F::LayerNormFuncOptions({x.size(-1)})
                              .weight(w.at(n + ".weight"))
                              .bias(w.at(n + ".bias"))
                              .eps(eps));
}

torch::Tensor linear(const torch::Tensor& x, const Dinov2StateDict& w, const std::string& n) {
  return F::linear(x, w.at(n + ".weight"), w.at(n + ".bias"));
}

}  // namespace

Dinov2StateDict random_dinov2_weights(const Dinov2Arch& arch, std::uint64_t seed) {
  auto g = at::detail::createCPUGenerator(seed);
  Dinov2StateDict out;
  for (const auto& spec : dinov2_tensor_specs(arch)) {
    const std::string& n = spec.name;
    torch::Tensor t;
    if (ends_with(n, "norm1.weight") || ends_with(n, "norm2.weight") || n == "layernorm.weight") {
      t = uniform(spec.shape, 0.8, 1.2, g);
    } else if (ends_with(n, "lambda1")) {
      t = uniform(spec.shape, 0.1, 1.0, g);
    } else if (ends_with(n, ".weight") && spec.shape.size() >= 2) {
      std::int64_t fan_in = 1;
      for (std::size_t i = 1; i < spec.shape.size(); ++i) fan_in *= spec.shape[i];
      const double a = 1.0 / std::sqrt(static_cast<double>(fan_in));
      t = uniform(spec.shape, -a, a, g);
    } else if (ends_with(n, ".bias")) {
      t = uniform(spec.shape, -0.1, 0.1, g);
    } else {  // cls, mask, register tokens, position embeddings
      t = uniform(spec.shape, -1.0, 1.0, g);
    }
    out[n] = t.contiguous();
  }
  return out;
}

std::vector<std::byte> serialize_dinov2_weights(const Dinov2StateDict& weights, Dtype dtype) {
  std::vector<torch::Tensor> stored;
  std::vector<TensorToWrite> tensors;
  stored.reserve(weights.size());
  for (const auto& [name, t] : weights) {
    stored.push_back(t.to(torch_dtype(dtype)).contiguous());
    const torch::Tensor& s = stored.back();
    tensors.push_back({name,
                       dtype,
                       s.sizes().vec(),
                       {static_cast<const std::byte*>(s.data_ptr()),
                        static_cast<std::size_t>(s.numel() * s.element_size())}});
  }
  return serialize_safetensors("dinov2-random.safetensors", tensors);
}

Dinov2StateDict round_dinov2_weights(const Dinov2StateDict& weights, Dtype dtype) {
  Dinov2StateDict out;
  for (const auto& [name, t] : weights) out[name] = t.to(torch_dtype(dtype)).to(torch::kFloat32);
  return out;
}

torch::Tensor dinov2_reference_forward(const Dinov2StateDict& w, const Dinov2Arch& arch,
                                       PosEmbedInterpolation interpolation,
                                       const torch::Tensor& pixels) {
  const std::int64_t D = arch.dim, G = arch.pos_grid, P = arch.patch, R = arch.registers;
  const std::int64_t gh = pixels.size(2) / P, gw = pixels.size(3) / P;
  const std::int64_t H = arch.heads, d = D / H;
  const double eps = arch.ln_eps;
  // Patch embedding: (1, D, gh, gw) -> (N, D).
  auto patches = F::conv2d(
      pixels, w.at("embeddings.patch_embeddings.projection.weight"),
      F::Conv2dFuncOptions().bias(w.at("embeddings.patch_embeddings.projection.bias")).stride(P));
  patches = patches.flatten(2).transpose(1, 2)[0];
  // Position embedding, interpolated in float32 as (1, D, G, G).
  const auto pos = w.at("embeddings.position_embeddings")[0];
  const auto grid = pos.slice(0, 1).reshape({1, G, G, D}).permute({0, 3, 1, 2});
  auto opts = F::InterpolateFuncOptions().mode(torch::kBicubic).align_corners(false);
  if (interpolation == PosEmbedInterpolation::kBicubicOffset) {
    opts.scale_factor(std::vector<double>{(gh + 0.1) / static_cast<double>(G),
                                          (gw + 0.1) / static_cast<double>(G)})
        .recompute_scale_factor(false);
  } else {
    opts.size(std::vector<std::int64_t>{gh, gw});
    opts.antialias(interpolation == PosEmbedInterpolation::kBicubicAntialias);
  }
  const auto patch_pos = F::interpolate(grid, opts).permute({0, 2, 3, 1}).reshape({gh * gw, D});
  const auto cls = w.at("embeddings.cls_token").reshape({1, D}) + pos.slice(0, 0, 1);
  std::vector<torch::Tensor> parts{cls};
  if (R > 0) parts.push_back(w.at("embeddings.register_tokens").reshape({R, D}));
  parts.push_back(patches + patch_pos);
  auto x = torch::cat(parts, 0);  // (T, D)
  const std::int64_t T = x.size(0);

  for (int i = 0; i < arch.depth; ++i) {
    const std::string l = "encoder.layer." + std::to_string(i) + ".";
    auto h = layer_norm(x, w, l + "norm1", eps);
    auto heads = [&](const torch::Tensor& t) { return t.reshape({T, H, d}).transpose(0, 1); };
    const auto q = heads(linear(h, w, l + "attention.attention.query"));
    const auto k = heads(linear(h, w, l + "attention.attention.key"));
    const auto v = heads(linear(h, w, l + "attention.attention.value"));
    const auto scores = torch::matmul(q, k.transpose(-2, -1)) * std::pow(double(d), -0.5);
    const auto o = torch::matmul(torch::softmax(scores, -1), v).transpose(0, 1).reshape({T, D});
    x = x + linear(o, w, l + "attention.output.dense") * w.at(l + "layer_scale1.lambda1");
    h = layer_norm(x, w, l + "norm2", eps);
    torch::Tensor m;
    if (arch.swiglu) {
      const auto ab = linear(h, w, l + "mlp.weights_in").chunk(2, -1);
      m = linear(F::silu(ab[0]) * ab[1], w, l + "mlp.weights_out");
    } else {
      m = linear(F::gelu(linear(h, w, l + "mlp.fc1")), w, l + "mlp.fc2");
    }
    x = x + m * w.at(l + "layer_scale2.lambda1");
  }
  return layer_norm(x, w, "layernorm", eps).slice(0, 1 + R);
}

torch::Tensor dinov2_reference_preprocess(const torch::Tensor& rgb_hwc_u8, int input_h, int input_w,
                                          bool round_to_u8, bool antialias) {
  auto x = rgb_hwc_u8.permute({2, 0, 1}).unsqueeze(0).to(torch::kFloat32);
  x = F::interpolate(x, F::InterpolateFuncOptions()
                            .size(std::vector<std::int64_t>{input_h, input_w})
                            .mode(torch::kBilinear)
                            .align_corners(false)
                            .antialias(antialias));
  if (round_to_u8) x = torch::floor(x + 0.5).clamp(0.0, 255.0);
  x = x / 255.0;
  const auto mean = torch::tensor({0.485f, 0.456f, 0.406f}).reshape({1, 3, 1, 1});
  const auto std = torch::tensor({0.229f, 0.224f, 0.225f}).reshape({1, 3, 1, 1});
  return (x - mean) / std;
}

}  // namespace gendp::train
