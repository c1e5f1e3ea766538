#include "core/dinov2_weights.h"

#include <filesystem>
#include <string>

#include "core/init_error.h"
#include "kernels/attention.h"

namespace gendp {

namespace {

using Shape = std::vector<std::int64_t>;

std::string layer(int i) {
  std::string s = "encoder.layer.";
  s += std::to_string(i);
  s += '.';
  return s;
}

bool loadable_dtype(Dtype d) {
  return d == Dtype::kF32 || d == Dtype::kBF16 || d == Dtype::kF16;
}

}  // namespace

std::vector<Dinov2TensorSpec> dinov2_tensor_specs(const Dinov2Arch& a) {
  const std::int64_t D = a.dim, G = a.pos_grid, P = a.patch, Hm = a.mlp_hidden;
  std::vector<Dinov2TensorSpec> s;
  s.push_back({"embeddings.cls_token", {1, 1, D}});
  s.push_back({"embeddings.mask_token", {1, D}});
  if (a.registers > 0) s.push_back({"embeddings.register_tokens", {1, a.registers, D}});
  s.push_back({"embeddings.position_embeddings", {1, 1 + G * G, D}});
  s.push_back({"embeddings.patch_embeddings.projection.weight", {D, 3, P, P}});
  s.push_back({"embeddings.patch_embeddings.projection.bias", {D}});
  for (int i = 0; i < a.depth; ++i) {
    const std::string l = layer(i);
    s.push_back({l + "norm1.weight", {D}});
    s.push_back({l + "norm1.bias", {D}});
    for (const char* qkv : {"query", "key", "value"}) {
      s.push_back({l + "attention.attention." + qkv + ".weight", {D, D}});
      s.push_back({l + "attention.attention." + qkv + ".bias", {D}});
    }
    s.push_back({l + "attention.output.dense.weight", {D, D}});
    s.push_back({l + "attention.output.dense.bias", {D}});
    s.push_back({l + "layer_scale1.lambda1", {D}});
    s.push_back({l + "norm2.weight", {D}});
    s.push_back({l + "norm2.bias", {D}});
    if (a.swiglu) {
      s.push_back({l + "mlp.weights_in.weight", {2 * Hm, D}});
      s.push_back({l + "mlp.weights_in.bias", {2 * Hm}});
      s.push_back({l + "mlp.weights_out.weight", {D, Hm}});
      s.push_back({l + "mlp.weights_out.bias", {D}});
    } else {
      s.push_back({l + "mlp.fc1.weight", {Hm, D}});
      s.push_back({l + "mlp.fc1.bias", {Hm}});
      s.push_back({l + "mlp.fc2.weight", {D, Hm}});
      s.push_back({l + "mlp.fc2.bias", {D}});
    }
    s.push_back({l + "layer_scale2.lambda1", {D}});
  }
  s.push_back({"layernorm.weight", {D}});
  s.push_back({"layernorm.bias", {D}});
  return s;
}

void check_dinov2_tensors(const SafetensorsFile& file, const Dinov2Arch& arch,
                          const std::string& expected_repo) {
  const auto specs = dinov2_tensor_specs(arch);
  std::vector<std::string> names;
  names.reserve(specs.size());
  for (const auto& s : specs) names.push_back(s.name);
  file.check_exact_names(names);
  for (const auto& s : specs) {
    const TensorInfo* t = file.find(s.name);
    if (!loadable_dtype(t->dtype)) {
      throw InitError("safetensors '" + file.path() + "': tensor \"" + s.name + "\": dtype " +
                      dtype_name(t->dtype) + " is not supported (F32, BF16 or F16)");
    }
    try {
      file.expect(s.name, t->dtype, s.shape);
    } catch (const InitError& e) {
      throw InitError(std::string(e.what()) + " (is this the model.safetensors of " +
                      expected_repo + "?)");
    }
  }
}

SafetensorsFile open_dinov2_weights(const std::string& path, const std::string& hf_repo) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InitError("dinov2 weights: no file at '" + path + "'. Download model.safetensors from " +
                    "the Hugging Face repo " + hf_repo + " (https://huggingface.co/" + hf_repo +
                    "/resolve/main/model.safetensors) and put it at '" + path +
                    "' (or set backbone.weights to where it is)");
  }
  return SafetensorsFile::read(path);
}

Dinov2WeightBuffers::Dinov2WeightBuffers(const Dinov2Arch& arch, ArenaPlan& plan) : arch_(arch) {
  arch_.validate();
  const std::size_t D = arch.dim, P = arch.patch, Hm = arch.mlp_hidden;
  const std::size_t fc1_rows = arch.swiglu ? 2 * Hm : Hm;
  auto f = [&](const std::string& n, std::size_t count) {
    return plan.persistent_array<float>("dinov2." + n, count);
  };
  patch_w_ = f("patch_w", D * 3 * P * P);
  patch_b_ = f("patch_b", D);
  cls_ = f("cls", D);
  if (arch.registers > 0) registers_ = f("registers", arch.registers * D);
  ln_w_ = f("ln_w", D);
  ln_b_ = f("ln_b", D);
  for (int i = 0; i < arch.depth; ++i) {
    std::string l = "l";  // built by appending: GCC 12 warns (-Wrestrict) on "l" + string
    l += std::to_string(i);
    l += '.';
    Block b;
    b.norm1_w = f(l + "norm1_w", D);
    b.norm1_b = f(l + "norm1_b", D);
    b.qkv_w = f(l + "qkv_w", 3 * D * D);
    b.qkv_b = f(l + "qkv_b", 3 * D);
    b.proj_w = f(l + "proj_w", D * D);
    b.proj_b = f(l + "proj_b", D);
    b.ls1 = f(l + "ls1", D);
    b.norm2_w = f(l + "norm2_w", D);
    b.norm2_b = f(l + "norm2_b", D);
    b.fc1_w = f(l + "fc1_w", fc1_rows * D);
    b.fc1_b = f(l + "fc1_b", fc1_rows);
    b.fc2_w = f(l + "fc2_w", D * Hm);
    b.fc2_b = f(l + "fc2_b", D);
    b.ls2 = f(l + "ls2", D);
    blocks_.push_back(b);
  }
}

std::size_t Dinov2WeightBuffers::pos_raw_floats() const {
  const std::size_t G = arch_.pos_grid;
  return (1 + G * G) * static_cast<std::size_t>(arch_.dim);
}

void Dinov2WeightBuffers::load(const SafetensorsFile& file, const std::string& expected_repo,
                               const Arena& arena, std::span<float> pos_raw) const {
  check_dinov2_tensors(file, arch_, expected_repo);
  auto into = [&](const std::string& name, std::span<float> dst) {
    file.to_f32(*file.find(name), dst);
  };
  auto buf = [&](BufferHandle h) { return arena.view<float>(h); };
  if (pos_raw.size() != pos_raw_floats()) {
    throw InitError("dinov2 weights: pos_raw buffer has the wrong size");
  }
  into("embeddings.position_embeddings", pos_raw);
  into("embeddings.patch_embeddings.projection.weight", buf(patch_w_));
  into("embeddings.patch_embeddings.projection.bias", buf(patch_b_));
  into("embeddings.cls_token", buf(cls_));
  if (arch_.registers > 0) into("embeddings.register_tokens", buf(registers_));
  into("layernorm.weight", buf(ln_w_));
  into("layernorm.bias", buf(ln_b_));
  const std::size_t D = arch_.dim;
  const float scale = kernels::attention_scale(static_cast<std::size_t>(arch_.head_dim()));
  for (int i = 0; i < arch_.depth; ++i) {
    const Block& b = blocks_[i];
    const std::string l = layer(i);
    into(l + "norm1.weight", buf(b.norm1_w));
    into(l + "norm1.bias", buf(b.norm1_b));
    const auto qkv_w = buf(b.qkv_w), qkv_b = buf(b.qkv_b);
    const char* parts[] = {"query", "key", "value"};
    for (std::size_t p = 0; p < 3; ++p) {
      const std::string n = l + "attention.attention." + parts[p];
      into(n + ".weight", qkv_w.subspan(p * D * D, D * D));
      into(n + ".bias", qkv_b.subspan(p * D, D));
    }
    // Fold the attention scale into q (softmax(q·k^T·s) == softmax((s·q)·k^T)).
    for (std::size_t k = 0; k < D * D; ++k) qkv_w[k] *= scale;
    for (std::size_t k = 0; k < D; ++k) qkv_b[k] *= scale;
    into(l + "attention.output.dense.weight", buf(b.proj_w));
    into(l + "attention.output.dense.bias", buf(b.proj_b));
    into(l + "layer_scale1.lambda1", buf(b.ls1));
    into(l + "norm2.weight", buf(b.norm2_w));
    into(l + "norm2.bias", buf(b.norm2_b));
    const std::string in = arch_.swiglu ? "mlp.weights_in" : "mlp.fc1";
    const std::string out = arch_.swiglu ? "mlp.weights_out" : "mlp.fc2";
    into(l + in + ".weight", buf(b.fc1_w));
    into(l + in + ".bias", buf(b.fc1_b));
    into(l + out + ".weight", buf(b.fc2_w));
    into(l + out + ".bias", buf(b.fc2_b));
    into(l + "layer_scale2.lambda1", buf(b.ls2));
  }
}

Dinov2Params Dinov2WeightBuffers::params(const Arena& arena) const {
  auto p = [&](BufferHandle h) -> const float* {
    return h.valid() ? arena.view<float>(h).data() : nullptr;
  };
  Dinov2Params out{p(patch_w_), p(patch_b_), p(cls_), p(registers_), p(ln_w_), p(ln_b_), {}};
  for (const Block& b : blocks_) {
    out.blocks.push_back({p(b.norm1_w), p(b.norm1_b), p(b.qkv_w), p(b.qkv_b), p(b.proj_w),
                          p(b.proj_b), p(b.ls1), p(b.norm2_w), p(b.norm2_b), p(b.fc1_w), p(b.fc1_b),
                          p(b.fc2_w), p(b.fc2_b), p(b.ls2)});
  }
  return out;
}

}  // namespace gendp
