#include "core/policy_weights.h"

#include "kernels/half_float.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/init_error.h"
#include "core/safetensors.h"

namespace gendp {
namespace {

using Shape = std::vector<std::int64_t>;

void add(std::vector<TensorSpec>& out, const std::string& name, Shape shape) {
  out.push_back({name, std::move(shape)});
}

void conv_block(std::vector<TensorSpec>& out, const std::string& p, int cin, int cout, int k) {
  add(out, p + "block.0.weight", {cout, cin, k});
  add(out, p + "block.0.bias", {cout});
  add(out, p + "block.1.weight", {cout});
  add(out, p + "block.1.bias", {cout});
}

void res_block(std::vector<TensorSpec>& out, const std::string& p, int cin, int cout,
               const PolicyConfig& c) {
  const int k = c.unet.kernel_size;
  conv_block(out, p + "blocks.0.", cin, cout, k);
  conv_block(out, p + "blocks.1.", cout, cout, k);
  const int cond_channels = c.unet.cond_predict_scale ? 2 * cout : cout;
  add(out, p + "cond_encoder.1.weight", {cond_channels, c.cond_dim()});
  add(out, p + "cond_encoder.1.bias", {cond_channels});
  if (cin != cout) {
    add(out, p + "residual_conv.weight", {cout, cin, 1});
    add(out, p + "residual_conv.bias", {cout});
  }
}

std::string floats_text(std::span<const float> v) {
  std::string s;
  char buf[32];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v[i]));
    if (i) s += ',';
    s += buf;
  }
  return s;
}

std::vector<float> parse_floats(const std::string& path, const std::string& key,
                                const std::string& text, std::size_t expected) {
  std::vector<float> v;
  const char* p = text.c_str();
  while (*p) {
    char* end = nullptr;
    errno = 0;
    const float f = std::strtof(p, &end);
    if (end == p || errno == ERANGE || !std::isfinite(f)) {
      throw InitError("policy weights '" + path + "': metadata '" + key + "': value " +
                      std::to_string(v.size()) + " is not a finite float");
    }
    v.push_back(f);
    p = end;
    if (*p == ',') {
      ++p;
      if (!*p) break;
    } else if (*p) {
      throw InitError("policy weights '" + path + "': metadata '" + key +
                      "': expected ',' after value " + std::to_string(v.size() - 1));
    }
  }
  if (v.size() != expected) {
    throw InitError("policy weights '" + path + "': metadata '" + key + "' holds " +
                    std::to_string(v.size()) + " values, the config's action_dim is " +
                    std::to_string(expected));
  }
  return v;
}

std::size_t numel(const Shape& s) {
  std::size_t n = 1;
  for (auto d : s) n *= static_cast<std::size_t>(d);
  return n;
}

}  // namespace

std::vector<TensorSpec> point_encoder_tensor_specs(const PointEncoderConfig& e) {
  std::vector<TensorSpec> out;
  const std::vector<int>* mlps[3] = {&e.sa1.mlp, &e.sa2.mlp, &e.sa3_mlp};
  int in = e.in_channels;
  for (int level = 0; level < 3; ++level) {
    const std::string p = "sa" + std::to_string(level + 1) + ".mlp_convs.";
    int last = in;
    for (std::size_t j = 0; j < mlps[level]->size(); ++j) {
      const int o = (*mlps[level])[j];
      add(out, p + std::to_string(j) + ".weight", {o, last, 1, 1});
      add(out, p + std::to_string(j) + ".bias", {o});
      last = o;
    }
    in = 3 + last;  // the next level groups relative (SA2) or absolute (SA3) xyz + features
  }
  add(out, "fc1.weight", {e.head_hidden, e.sa3_mlp.back()});
  add(out, "fc1.bias", {e.head_hidden});
  add(out, "fc2.weight", {e.out_dim, e.head_hidden});
  add(out, "fc2.bias", {e.out_dim});
  return out;
}

std::vector<TensorSpec> unet_tensor_specs(const PolicyConfig& c) {
  std::vector<TensorSpec> out;
  const int d = c.unet.step_embed_dim;
  add(out, "diffusion_step_encoder.1.weight", {4 * d, d});
  add(out, "diffusion_step_encoder.1.bias", {4 * d});
  add(out, "diffusion_step_encoder.3.weight", {d, 4 * d});
  add(out, "diffusion_step_encoder.3.bias", {d});
  std::vector<int> all{c.action_dim()};
  all.insert(all.end(), c.unet.down_dims.begin(), c.unet.down_dims.end());
  const int levels = static_cast<int>(c.unet.down_dims.size());
  for (int i = 0; i < levels; ++i) {
    const std::string p = "down_modules." + std::to_string(i) + ".";
    res_block(out, p + "0.", all[i], all[i + 1], c);
    res_block(out, p + "1.", all[i + 1], all[i + 1], c);
    if (i < levels - 1) {
      add(out, p + "2.conv.weight", {all[i + 1], all[i + 1], 3});
      add(out, p + "2.conv.bias", {all[i + 1]});
    }
  }
  const int mid = all.back();
  res_block(out, "mid_modules.0.", mid, mid, c);
  res_block(out, "mid_modules.1.", mid, mid, c);
  // Up path over reversed(in_out[1:]): (dim_in, dim_out) = (all[i], all[i + 1]), i = L-1..1.
  for (int u = 0; u < levels - 1; ++u) {
    const int i = levels - 1 - u;
    const std::string p = "up_modules." + std::to_string(u) + ".";
    res_block(out, p + "0.", 2 * all[i + 1], all[i], c);
    res_block(out, p + "1.", all[i], all[i], c);
    add(out, p + "2.conv.weight", {all[i], all[i], 4});
    add(out, p + "2.conv.bias", {all[i]});
  }
  const int start = c.unet.down_dims.front();
  conv_block(out, "final_conv.0.", start, start, c.unet.kernel_size);
  add(out, "final_conv.1.weight", {c.action_dim(), start, 1});
  add(out, "final_conv.1.bias", {c.action_dim()});
  return out;
}

std::vector<TensorSpec> policy_tensor_specs(const PolicyConfig& config) {
  std::vector<TensorSpec> out;
  for (auto& s : point_encoder_tensor_specs(config.encoder)) {
    out.push_back({kEncoderPrefix + s.name, std::move(s.shape)});
  }
  for (auto& s : unet_tensor_specs(config)) {
    out.push_back({kUnetPrefix + s.name, std::move(s.shape)});
  }
  return out;
}

std::map<std::string, std::string, std::less<>> policy_metadata(const PolicyConfig& config,
                                                                const MinMaxNormalizer& actions) {
  std::map<std::string, std::string, std::less<>> m;
  m["gendp.format"] = kPolicyFormat;
  for (auto& [k, v] : config.architecture_metadata()) m[k] = v;
  m["gendp.normalizer.action.min"] = floats_text(actions.min());
  m["gendp.normalizer.action.max"] = floats_text(actions.max());
  return m;
}

PolicyWeights PolicyWeights::load(const std::string& path, const PolicyConfig& config) {
  config.validate();
  const SafetensorsFile file = SafetensorsFile::read(path);
  const std::string where = "policy weights '" + path + "': ";
  const auto& meta = file.metadata();

  auto format = meta.find("gendp.format");
  if (format == meta.end()) throw InitError(where + "metadata key 'gendp.format' missing");
  if (format->second != kPolicyFormat) {
    throw InitError(where + "metadata 'gendp.format' = '" + format->second + "', expected '" +
                    kPolicyFormat + "'");
  }
  const auto arch = config.architecture_metadata();
  for (const auto& [key, want] : arch) {
    auto it = meta.find(key);
    if (it == meta.end()) throw InitError(where + "metadata key '" + key + "' missing");
    if (it->second != want) {
      throw InitError(where + "metadata '" + key + "' = '" + it->second + "' but the config has '" +
                      want + "'");
    }
  }
  for (const auto& [key, value] : meta) {
    if (key.rfind("gendp.policy.", 0) == 0 && !arch.count(key)) {
      throw InitError(where + "unexpected metadata key '" + key + "'");
    }
  }

  const auto specs = policy_tensor_specs(config);
  std::vector<std::string> names;
  names.reserve(specs.size());
  for (const auto& s : specs) names.push_back(s.name);
  file.check_exact_names(names);

  PolicyWeights w;
  w.allocate(specs);
  std::size_t offset = 0;
  for (const auto& s : specs) {
    const TensorInfo* found = file.find(s.name);
    const TensorInfo& t = file.expect(
        s.name, found && found->dtype == Dtype::kF16 ? Dtype::kF16 : Dtype::kF32, s.shape);
    const std::size_t n = numel(s.shape);
    float* dst = w.place(s, offset);
    file.to_f32(t, std::span<float>(dst, n));
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(dst[i])) {
        throw InitError(where + "tensor \"" + s.name + "\": element " + std::to_string(i) +
                        " is not finite");
      }
    }
  }

  const std::size_t da = static_cast<std::size_t>(config.action_dim());
  std::vector<float> stats[2];
  const char* keys[2] = {"gendp.normalizer.action.min", "gendp.normalizer.action.max"};
  for (int i = 0; i < 2; ++i) {
    auto it = meta.find(keys[i]);
    if (it == meta.end()) throw InitError(where + "metadata key '" + keys[i] + "' missing");
    stats[i] = parse_floats(path, keys[i], it->second, da);
  }
  const std::string what = where + "normalizer.action";
  w.normalizer_ = MinMaxNormalizer(stats[0], stats[1], what.c_str());
  return w;
}

void PolicyWeights::allocate(const std::vector<TensorSpec>& specs) {
  std::size_t total = 0;
  for (const auto& s : specs) total += (numel(s.shape) + 15) / 16 * 16;
  storage_.assign(total + 16, 0.0f);
  const auto addr = reinterpret_cast<std::uintptr_t>(storage_.data());
  base_ = storage_.data() + ((64 - addr % 64) % 64) / sizeof(float);
}

float* PolicyWeights::place(const TensorSpec& s, std::size_t& offset) {
  const std::size_t n = numel(s.shape);
  float* p = base_ + offset;
  index_[s.name] = {offset, n};
  parameters_ += n;
  offset += (n + 15) / 16 * 16;  // every tensor starts 64-byte aligned
  return p;
}

PolicyWeights PolicyWeights::from_tensors(
    const PolicyConfig& config, const MinMaxNormalizer& actions,
    const std::map<std::string, std::vector<float>>& tensors) {
  config.validate();
  if (actions.dim() != static_cast<std::size_t>(config.action_dim())) {
    throw InitError("policy weights: normaliser has " + std::to_string(actions.dim()) +
                    " dimensions, action_dim is " + std::to_string(config.action_dim()));
  }
  const auto specs = policy_tensor_specs(config);
  if (tensors.size() != specs.size()) {
    throw InitError("policy weights: " + std::to_string(tensors.size()) + " tensors given, the " +
                    "layout has " + std::to_string(specs.size()));
  }
  PolicyWeights w;
  w.allocate(specs);
  std::size_t offset = 0;
  for (const auto& s : specs) {
    auto it = tensors.find(s.name);
    if (it == tensors.end()) throw InitError("policy weights: tensor \"" + s.name + "\" missing");
    if (it->second.size() != numel(s.shape)) {
      throw InitError("policy weights: tensor \"" + s.name + "\" has " +
                      std::to_string(it->second.size()) + " values, expected " +
                      std::to_string(numel(s.shape)));
    }
    std::copy(it->second.begin(), it->second.end(), w.place(s, offset));
  }
  w.normalizer_ = actions;
  return w;
}

std::span<const float> PolicyWeights::tensor(std::string_view name) const {
  auto it = index_.find(name);
  if (it == index_.end()) {
    throw InitError("policy weights: no tensor \"" + std::string(name) + "\"");
  }
  return {base_ + it->second.first, it->second.second};
}

void write_policy_weights(const std::string& path, const PolicyConfig& config,
                          const MinMaxNormalizer& actions,
                          const std::map<std::string, std::vector<float>>& tensors,
                          const std::map<std::string, std::string, std::less<>>& extra_metadata,
                          bool half) {
  config.validate();
  if (actions.dim() != static_cast<std::size_t>(config.action_dim())) {
    throw InitError("policy weights '" + path + "': normaliser has " +
                    std::to_string(actions.dim()) + " dimensions, action_dim is " +
                    std::to_string(config.action_dim()));
  }
  const auto specs = policy_tensor_specs(config);
  std::vector<TensorToWrite> out;
  out.reserve(specs.size());
  std::vector<std::vector<std::uint16_t>> halves;  // F16 copies (kept alive until written)
  halves.reserve(specs.size());
  for (const auto& s : specs) {
    auto it = tensors.find(s.name);
    if (it == tensors.end()) {
      throw InitError("policy weights '" + path + "': tensor \"" + s.name + "\" missing");
    }
    if (it->second.size() != numel(s.shape)) {
      throw InitError("policy weights '" + path + "': tensor \"" + s.name + "\" has " +
                      std::to_string(it->second.size()) + " values, " +
                      describe_tensor_type(Dtype::kF32, s.shape) + " needs " +
                      std::to_string(numel(s.shape)));
    }
    if (half) {
      for (std::size_t i = 0; i < it->second.size(); ++i) {
        if (!(std::fabs(it->second[i]) <= 65504.0f)) {
          throw InitError("policy weights '" + path + "': tensor \"" + s.name + "\": element " +
                          std::to_string(i) + " does not fit F16");
        }
      }
      halves.emplace_back(it->second.size());
      kernels::f32_to_f16(it->second.data(), halves.back().data(), it->second.size());
      out.push_back({s.name, Dtype::kF16, s.shape,
                     std::as_bytes(std::span<const std::uint16_t>(halves.back()))});
    } else {
      out.push_back(
          {s.name, Dtype::kF32, s.shape, std::as_bytes(std::span<const float>(it->second))});
    }
  }
  if (tensors.size() != specs.size()) {
    for (const auto& [name, v] : tensors) {
      bool known = false;
      for (const auto& s : specs) known = known || s.name == name;
      if (!known) {
        throw InitError("policy weights '" + path + "': unexpected tensor \"" + name + "\"");
      }
    }
  }
  auto meta = policy_metadata(config, actions);
  for (const auto& [key, value] : extra_metadata) {
    if (key.rfind("gendp.policy.", 0) == 0 || key.rfind("gendp.normalizer.", 0) == 0 ||
        key == "gendp.format") {
      throw InitError("policy weights '" + path + "': extra metadata key '" + key +
                      "' is reserved");
    }
    meta[key] = value;
  }
  write_safetensors(path, out, meta);
}

}  // namespace gendp
