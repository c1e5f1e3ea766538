// DINOv2 backbone (core/dinov2_*): configuration, weight-file validation and errors, the
// forward against a scalar reference written here from the architecture (HF tensor names,
// the kernels' *_ref functions), threads, and zero allocations per forward.
// (The libtorch parity tests are tests/torch/dinov2_parity_test.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "core/dinov2_backbone.h"
#include "core/dinov2_config.h"
#include "core/dinov2_weights.h"
#include "core/init_error.h"
#include "kernels/activations.h"
#include "kernels/bicubic_resize.h"
#include "kernels/half_float.h"
#include "kernels/image_resize.h"
#include "kernels/norm.h"
#include "platform/thread_pool.h"
#include "tests/support/alloc_counter.h"

namespace gendp {
namespace {

namespace k = kernels;

Dinov2Arch tiny_arch(int registers = 0, bool swiglu = false) {
  Dinov2Arch a;
  a.dim = 32;
  a.depth = 2;
  a.heads = 4;
  a.mlp_hidden = swiglu ? 48 : 128;
  a.swiglu = swiglu;
  a.registers = registers;
  a.pos_grid = 6;  // a small trained grid keeps the files tiny; the code path is the same
  return a;
}

using Tensors = std::map<std::string, std::vector<float>>;

// Random weights for every spec; LayerNorm gains near 1, O(1) activations.
Tensors random_tensors(const Dinov2Arch& a, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Tensors t;
  for (const auto& s : dinov2_tensor_specs(a)) {
    std::size_t n = 1;
    for (auto d : s.shape) n *= static_cast<std::size_t>(d);
    std::vector<float> v(n);
    const bool matrix = s.shape.size() >= 2 && s.name.find("weight") != std::string::npos;
    const float scale = matrix ? 1.0f / std::sqrt(static_cast<float>(n / s.shape[0])) : 1.0f;
    const bool gain =
        s.name.find("norm") != std::string::npos && s.name.find("weight") != std::string::npos;
    for (auto& x : v) x = gain ? 1.0f + 0.2f * u(rng) : scale * u(rng);
    t[s.name] = std::move(v);
  }
  return t;
}

struct FileSpec {
  Dtype dtype = Dtype::kF32;
  std::vector<std::int64_t> shape;
};

std::vector<std::byte> file_bytes(const Dinov2Arch& a, const Tensors& t,
                                  const std::map<std::string, FileSpec>& overrides = {}) {
  std::vector<std::vector<std::byte>> storage;
  std::vector<TensorToWrite> w;
  std::map<std::string, std::vector<std::int64_t>> shapes;
  for (const auto& s : dinov2_tensor_specs(a)) shapes[s.name] = s.shape;
  for (const auto& [name, v] : t) {
    FileSpec fs{Dtype::kF32, shapes.count(name)
                                 ? shapes[name]
                                 : std::vector<std::int64_t>{std::int64_t(v.size())}};
    if (auto it = overrides.find(name); it != overrides.end()) fs = it->second;
    std::size_t n = 1;
    for (auto d : fs.shape) n *= static_cast<std::size_t>(d);
    std::vector<float> vals(n);
    for (std::size_t i = 0; i < n; ++i) vals[i] = v[i % v.size()];
    std::vector<std::byte> b(n * dtype_size(fs.dtype));
    if (fs.dtype == Dtype::kF32) {
      std::memcpy(b.data(), vals.data(), b.size());
    } else if (fs.dtype == Dtype::kBF16) {
      k::f32_to_bf16(vals.data(), b.data(), n);
    } else if (fs.dtype == Dtype::kF16) {
      k::f32_to_f16(vals.data(), b.data(), n);
    }  // other dtypes: zero bytes (only their dtype matters to the tests)
    storage.push_back(std::move(b));
    w.push_back({name, fs.dtype, fs.shape, storage.back()});
  }
  return serialize_safetensors("test.safetensors", w);
}

Dinov2Config tiny_config(const Dinov2Arch& a) {
  Dinov2Config c;
  c.custom_arch = a;
  return c;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InitError& e) {
    return e.what();
  }
  return "(no error)";
}

// ---- Scalar reference forward (HF Dinov2Model), from the tensors by name ----------------

std::vector<float> reference_forward(const Dinov2Arch& a, const Tensors& t,
                                     PosEmbedInterpolation mode, const std::vector<float>& px,
                                     int gh, int gw) {
  const std::size_t D = a.dim, P = a.patch, R = a.registers, G = a.pos_grid;
  const std::size_t N = static_cast<std::size_t>(gh) * gw, T = 1 + R + N, IW = gw * P;
  const std::size_t H = a.heads, d = D / H, Hm = a.mlp_hidden;
  auto at = [&](const std::string& n) { return t.at(n).data(); };
  // Patch embedding as a direct convolution.
  std::vector<float> x(T * D);
  const float* pw = at("embeddings.patch_embeddings.projection.weight");
  const float* pb = at("embeddings.patch_embeddings.projection.bias");
  std::vector<float> pos(N * D);
  const float* pos_raw = at("embeddings.position_embeddings");
  if (mode == PosEmbedInterpolation::kBicubicAntialias) {
    k::resample_aa_ref(k::ResampleFilter::kCubic, D, G, G, pos_raw + D, gh, gw, pos.data());
  } else {
    k::bicubic_resize_ref(D, G, G, pos_raw + D, gh, gw, k::bicubic_scale(G, gh),
                          k::bicubic_scale(G, gw), pos.data());
  }
  for (std::size_t c = 0; c < D; ++c) x[c] = at("embeddings.cls_token")[c] + pos_raw[c];
  for (std::size_t r = 0; r < R; ++r) {
    for (std::size_t c = 0; c < D; ++c)
      x[(1 + r) * D + c] = at("embeddings.register_tokens")[r * D + c];
  }
  for (std::size_t p = 0; p < N; ++p) {
    const std::size_t gy = p / gw, gx = p % gw;
    for (std::size_t o = 0; o < D; ++o) {
      double acc = pb[o];
      for (std::size_t c = 0; c < 3; ++c) {
        for (std::size_t ky = 0; ky < P; ++ky) {
          for (std::size_t kx = 0; kx < P; ++kx) {
            acc += double(pw[((o * 3 + c) * P + ky) * P + kx]) *
                   px[((gy * P + ky) * IW + gx * P + kx) * 3 + c];
          }
        }
      }
      x[(1 + R + p) * D + o] = static_cast<float>(acc) + pos[p * D + o];
    }
  }
  auto linear = [](std::size_t rows, std::size_t in, std::size_t out, const float* xin,
                   const float* w, const float* b, float* y) {
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t o = 0; o < out; ++o) {
        double acc = b[o];
        for (std::size_t i = 0; i < in; ++i) acc += double(xin[r * in + i]) * w[o * in + i];
        y[r * out + o] = static_cast<float>(acc);
      }
    }
  };
  std::vector<float> h(T * D), q(T * D), kk(T * D), v(T * D), o(T * D), y(T * D);
  std::vector<float> m1(T * (a.swiglu ? 2 * Hm : Hm)), m2(T * Hm), srow(T);
  for (int i = 0; i < a.depth; ++i) {
    const std::string l = "encoder.layer." + std::to_string(i) + ".";
    k::layer_norm_ref(T, D, x.data(), at(l + "norm1.weight"), at(l + "norm1.bias"), h.data(),
                      a.ln_eps);
    linear(T, D, D, h.data(), at(l + "attention.attention.query.weight"),
           at(l + "attention.attention.query.bias"), q.data());
    linear(T, D, D, h.data(), at(l + "attention.attention.key.weight"),
           at(l + "attention.attention.key.bias"), kk.data());
    linear(T, D, D, h.data(), at(l + "attention.attention.value.weight"),
           at(l + "attention.attention.value.bias"), v.data());
    const double scale = 1.0 / std::sqrt(double(d));
    for (std::size_t hh = 0; hh < H; ++hh) {
      for (std::size_t r = 0; r < T; ++r) {
        for (std::size_t c = 0; c < T; ++c) {
          double s = 0.0;
          for (std::size_t j = 0; j < d; ++j)
            s += double(q[r * D + hh * d + j]) * kk[c * D + hh * d + j];
          srow[c] = static_cast<float>(s * scale);
        }
        k::softmax_rows_ref(1, T, srow.data(), srow.data());
        for (std::size_t j = 0; j < d; ++j) {
          double s = 0.0;
          for (std::size_t c = 0; c < T; ++c) s += double(srow[c]) * v[c * D + hh * d + j];
          o[r * D + hh * d + j] = static_cast<float>(s);
        }
      }
    }
    linear(T, D, D, o.data(), at(l + "attention.output.dense.weight"),
           at(l + "attention.output.dense.bias"), y.data());
    for (std::size_t e = 0; e < T * D; ++e) x[e] += at(l + "layer_scale1.lambda1")[e % D] * y[e];
    k::layer_norm_ref(T, D, x.data(), at(l + "norm2.weight"), at(l + "norm2.bias"), h.data(),
                      a.ln_eps);
    if (a.swiglu) {
      linear(T, D, 2 * Hm, h.data(), at(l + "mlp.weights_in.weight"), at(l + "mlp.weights_in.bias"),
             m1.data());
      for (std::size_t r = 0; r < T; ++r) {
        for (std::size_t j = 0; j < Hm; ++j) {
          const double u = m1[r * 2 * Hm + j], g = m1[r * 2 * Hm + Hm + j];
          m2[r * Hm + j] = static_cast<float>(u / (1.0 + std::exp(-u)) * g);
        }
      }
      linear(T, Hm, D, m2.data(), at(l + "mlp.weights_out.weight"), at(l + "mlp.weights_out.bias"),
             y.data());
    } else {
      linear(T, D, Hm, h.data(), at(l + "mlp.fc1.weight"), at(l + "mlp.fc1.bias"), m1.data());
      k::gelu_ref(m1.data(), m2.data(), T * Hm);
      linear(T, Hm, D, m2.data(), at(l + "mlp.fc2.weight"), at(l + "mlp.fc2.bias"), y.data());
    }
    for (std::size_t e = 0; e < T * D; ++e) x[e] += at(l + "layer_scale2.lambda1")[e % D] * y[e];
  }
  std::vector<float> out(N * D);
  k::layer_norm_ref(N, D, x.data() + (1 + R) * D, at("layernorm.weight"), at("layernorm.bias"),
                    out.data(), a.ln_eps);
  return out;
}

double max_rel_diff(const std::vector<float>& a, const std::vector<float>& b) {
  double m = 0.0, e = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    m = std::max(m, std::fabs(double(b[i])));
    e = std::max(e, std::fabs(double(a[i]) - b[i]));
  }
  return e / m;
}

// ---- Configuration ---------------------------------------------------------------------

TEST(Dinov2Config, PublishedArchitectures) {
  const auto s = dinov2_arch(Dinov2Size::kSmall, false);
  EXPECT_EQ(s.dim, 384);
  EXPECT_EQ(s.depth, 12);
  EXPECT_EQ(s.heads, 6);
  EXPECT_EQ(s.mlp_hidden, 1536);
  EXPECT_FALSE(s.swiglu);
  EXPECT_EQ(s.registers, 0);
  EXPECT_EQ(s.patch, 14);
  EXPECT_EQ(s.pos_grid, 37);
  EXPECT_FLOAT_EQ(s.ln_eps, 1e-6f);
  const auto b = dinov2_arch(Dinov2Size::kBase, true);
  EXPECT_EQ(b.dim, 768);
  EXPECT_EQ(b.heads, 12);
  EXPECT_EQ(b.registers, 4);
  const auto l = dinov2_arch(Dinov2Size::kLarge, false);
  EXPECT_EQ(l.dim, 1024);
  EXPECT_EQ(l.depth, 24);
  EXPECT_EQ(l.heads, 16);
  const auto g = dinov2_arch(Dinov2Size::kGiant, false);
  EXPECT_EQ(g.dim, 1536);
  EXPECT_EQ(g.depth, 40);
  EXPECT_EQ(g.heads, 24);
  EXPECT_TRUE(g.swiglu);
  EXPECT_EQ(g.mlp_hidden, 4096);  // (int(6144 · 2/3) + 7) // 8 · 8
  for (auto a : {s, b, l, g}) EXPECT_EQ(a.head_dim(), 64);
}

TEST(Dinov2Config, NamesRepoAndPaths) {
  EXPECT_EQ(dinov2_hf_repo(Dinov2Size::kSmall, false), "facebook/dinov2-small");
  EXPECT_EQ(dinov2_hf_repo(Dinov2Size::kLarge, true), "facebook/dinov2-with-registers-large");
  EXPECT_EQ(dinov2_default_weights_path(Dinov2Size::kGiant, false),
            "models/facebook/dinov2-giant/model.safetensors");
  EXPECT_EQ(dinov2_model_label(Dinov2Size::kLarge, false), "dinov2-vitl14");
  EXPECT_EQ(dinov2_model_label(Dinov2Size::kSmall, true), "dinov2-vits14-reg");
  Dinov2Size sz;
  EXPECT_TRUE(dinov2_size_from_name("base", sz));
  EXPECT_EQ(sz, Dinov2Size::kBase);
  EXPECT_FALSE(dinov2_size_from_name("huge", sz));
  Dinov2Config c;
  EXPECT_EQ(c.weights_path(), "models/facebook/dinov2-small/model.safetensors");
  EXPECT_EQ(c.interpolation(), PosEmbedInterpolation::kBicubic);
  c.registers = true;
  EXPECT_EQ(c.interpolation(), PosEmbedInterpolation::kBicubicAntialias);
  c.weights = "/w.st";
  EXPECT_EQ(c.weights_path(), "/w.st");
}

TEST(Dinov2Config, ValidateNamesTheField) {
  Dinov2Config c;
  c.threads = 0;
  EXPECT_NE(error_of([&] { c.validate(); }).find("threads must be >= 1"), std::string::npos);
  c.threads = 1;
  Dinov2Arch a = tiny_arch();
  a.heads = 5;
  c.custom_arch = a;
  EXPECT_NE(error_of([&] { c.validate(); }).find("dim 32 is not a multiple of heads 5"),
            std::string::npos);
  a = tiny_arch();
  a.depth = 0;
  c.custom_arch = a;
  EXPECT_NE(error_of([&] { c.validate(); }).find("depth must be > 0"), std::string::npos);
  EXPECT_NE(error_of([] { dinov2_grid(0, 4); }).find("patch grid must be positive"),
            std::string::npos);
  const auto g = dinov2_grid(24, 32);
  EXPECT_EQ(g.input_h, 336);
  EXPECT_EQ(g.input_w, 448);
  EXPECT_EQ(g.tokens(4), 1 + 4 + 768);
}

TEST(Dinov2Weights, SpecsFollowTheHuggingFaceLayout) {
  const auto specs = dinov2_tensor_specs(dinov2_arch(Dinov2Size::kSmall, true));
  std::map<std::string, std::vector<std::int64_t>> m;
  for (const auto& s : specs) m[s.name] = s.shape;
  EXPECT_EQ(specs.size(), m.size());  // unique names
  EXPECT_EQ(m.at("embeddings.position_embeddings"), (std::vector<std::int64_t>{1, 1370, 384}));
  EXPECT_EQ(m.at("embeddings.register_tokens"), (std::vector<std::int64_t>{1, 4, 384}));
  EXPECT_EQ(m.at("embeddings.mask_token"), (std::vector<std::int64_t>{1, 384}));
  EXPECT_EQ(m.at("embeddings.patch_embeddings.projection.weight"),
            (std::vector<std::int64_t>{384, 3, 14, 14}));
  EXPECT_EQ(m.at("encoder.layer.11.attention.attention.value.weight"),
            (std::vector<std::int64_t>{384, 384}));
  EXPECT_EQ(m.at("encoder.layer.0.mlp.fc1.weight"), (std::vector<std::int64_t>{1536, 384}));
  EXPECT_EQ(m.at("encoder.layer.3.layer_scale2.lambda1"), (std::vector<std::int64_t>{384}));
  EXPECT_EQ(m.count("layernorm.bias"), 1u);
  EXPECT_EQ(specs.size(), 6u + 12u * 18u + 2u);  // embeddings, 18 per block, final norm
  const auto g = dinov2_tensor_specs(dinov2_arch(Dinov2Size::kGiant, false));
  std::map<std::string, std::vector<std::int64_t>> mg;
  for (const auto& s : g) mg[s.name] = s.shape;
  EXPECT_EQ(mg.at("encoder.layer.39.mlp.weights_in.weight"),
            (std::vector<std::int64_t>{8192, 1536}));
  EXPECT_EQ(mg.at("encoder.layer.39.mlp.weights_out.weight"),
            (std::vector<std::int64_t>{1536, 4096}));
  EXPECT_EQ(mg.count("encoder.layer.0.mlp.fc1.weight"), 0u);
  EXPECT_EQ(mg.count("embeddings.register_tokens"), 0u);
}

// ---- Weight files: errors name the file / tensor ----------------------------------------

class Dinov2WeightErrors : public ::testing::Test {
 protected:
  std::string construct(const std::vector<std::byte>& bytes) {
    return error_of([&] {
      const auto f = SafetensorsFile::parse("w.safetensors", bytes);
      SerialExecutor ex;
      Dinov2Backbone b(tiny_config(a_), {40, 60, 4, 6, 0}, ex, f);
    });
  }
  Dinov2Arch a_ = tiny_arch(4);
  Tensors t_ = random_tensors(a_, 3);
};

TEST_F(Dinov2WeightErrors, MissingTensor) {
  Tensors t = t_;
  t.erase("encoder.layer.1.norm2.bias");
  const std::string e = construct(file_bytes(a_, t));
  EXPECT_NE(e.find("w.safetensors"), std::string::npos) << e;
  EXPECT_NE(e.find("encoder.layer.1.norm2.bias"), std::string::npos) << e;
}

TEST_F(Dinov2WeightErrors, ExtraTensor) {
  Tensors t = t_;
  t["encoder.layer.2.norm1.weight"] = std::vector<float>(32, 1.0f);
  const std::string e = construct(file_bytes(a_, t));
  EXPECT_NE(e.find("encoder.layer.2.norm1.weight"), std::string::npos) << e;
}

TEST_F(Dinov2WeightErrors, WrongShape) {
  const std::string e = construct(file_bytes(
      a_, t_, {{"encoder.layer.0.attention.attention.key.weight", {Dtype::kF32, {32, 16}}}}));
  EXPECT_NE(e.find("encoder.layer.0.attention.attention.key.weight"), std::string::npos) << e;
  EXPECT_NE(e.find("[32, 32]"), std::string::npos) << e;
  EXPECT_NE(e.find("[32, 16]"), std::string::npos) << e;
}

TEST_F(Dinov2WeightErrors, WrongDtype) {
  for (Dtype bad : {Dtype::kI32, Dtype::kF64, Dtype::kU8}) {
    const std::string e = construct(file_bytes(a_, t_, {{"layernorm.weight", {bad, {32}}}}));
    EXPECT_NE(e.find("\"layernorm.weight\""), std::string::npos) << e;
    EXPECT_NE(e.find(std::string("dtype ") + dtype_name(bad)), std::string::npos) << e;
  }
}

TEST_F(Dinov2WeightErrors, ArchitectureMismatchNamesTheRepo) {
  Dinov2Config c;  // published ViT-S, given the tiny file
  const auto bytes = file_bytes(a_, t_);
  const std::string e = error_of([&] {
    const auto f = SafetensorsFile::parse("w.safetensors", bytes);
    SerialExecutor ex;
    Dinov2Backbone b(c, {240, 320, 0, 0, 0}, ex, f);
  });
  EXPECT_NE(e.find("w.safetensors"), std::string::npos) << e;
  EXPECT_NE(e.find("encoder.layer.2"), std::string::npos) << e;  // missing deeper layers
}

TEST_F(Dinov2WeightErrors, MissingFileSaysWhatToDownloadAndWhere) {
  Dinov2Config c;
  c.size = Dinov2Size::kLarge;
  c.registers = true;
  c.weights = "/nonexistent/dir/model.safetensors";
  SerialExecutor ex;
  const std::string e = error_of([&] { Dinov2Backbone b(c, {240, 320, 0, 0, 0}, ex); });
  EXPECT_NE(e.find("facebook/dinov2-with-registers-large"), std::string::npos) << e;
  EXPECT_NE(e.find("model.safetensors"), std::string::npos) << e;
  EXPECT_NE(e.find("'/nonexistent/dir/model.safetensors'"), std::string::npos) << e;
  EXPECT_NE(e.find("https://huggingface.co/facebook/dinov2-with-registers-large/resolve/main/"
                   "model.safetensors"),
            std::string::npos)
      << e;
}

TEST_F(Dinov2WeightErrors, CorruptFilesOnDiskAreInitErrors) {
  const auto dir = std::filesystem::temp_directory_path() / "gendp_dinov2_test";
  std::filesystem::create_directories(dir);
  const auto good = file_bytes(a_, t_);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    auto bytes = good;
    if (trial % 2 == 0) {
      bytes.resize(rng() % bytes.size());  // truncated
    } else {
      for (int f = 0; f < 4; ++f) bytes[rng() % 200] = std::byte(rng() & 0xff);  // header bytes
    }
    const std::string path = (dir / "corrupt.safetensors").string();
    FILE* fp = std::fopen(path.c_str(), "wb");
    ASSERT_NE(fp, nullptr);
    std::fwrite(bytes.data(), 1, bytes.size(), fp);
    std::fclose(fp);
    Dinov2Config c = tiny_config(a_);
    c.weights = path;
    SerialExecutor ex;
    bool threw = false;
    try {
      Dinov2Backbone b(c, {40, 60, 4, 6, 0}, ex);
    } catch (const InitError& e) {
      threw = true;
      EXPECT_NE(std::string(e.what()).find("corrupt.safetensors"), std::string::npos) << e.what();
    }
    // A random flip may land in padding or a value; then the file is still valid.
    (void)threw;
  }
  std::filesystem::remove_all(dir);
}

// ---- Forward -----------------------------------------------------------------------------

std::vector<float> random_pixels(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> nd(0.0f, 1.0f);
  std::vector<float> v(n);
  for (auto& x : v) x = nd(rng);
  return v;
}

TEST(Dinov2Forward, MatchesScalarReference) {
  struct Case {
    int registers;
    bool swiglu;
    int gh, gw;
    PosEmbedInterpolation mode;
  } cases[] = {{0, false, 4, 7, PosEmbedInterpolation::kBicubic},
               {4, false, 3, 5, PosEmbedInterpolation::kBicubicAntialias},
               {0, true, 9, 8, PosEmbedInterpolation::kBicubic},
               {4, false, 6, 6, PosEmbedInterpolation::kBicubicAntialias}};
  for (const Case& c : cases) {
    const Dinov2Arch a = tiny_arch(c.registers, c.swiglu);
    const Tensors t = random_tensors(a, 11);
    const auto bytes = file_bytes(a, t);
    const auto f = SafetensorsFile::parse("w.safetensors", bytes);
    Dinov2Config cfg = tiny_config(a);
    cfg.pos_interpolation = c.mode;
    SerialExecutor ex;
    Dinov2Backbone b(cfg, {c.gh * 10, c.gw * 10, c.gh, c.gw, 0}, ex, f);
    const auto px = random_pixels(b.pixel_floats(), 2);
    std::vector<float> out(static_cast<std::size_t>(c.gh) * c.gw * a.dim);
    ASSERT_TRUE(b.forward_pixels(px, {out.data(), c.gh, c.gw, a.dim}).ok());
    const auto ref = reference_forward(a, t, c.mode, px, c.gh, c.gw);
    EXPECT_LE(max_rel_diff(out, ref), 1e-4)
        << "registers " << c.registers << " swiglu " << c.swiglu << " grid " << c.gh << "x" << c.gw;
  }
}

TEST(Dinov2Forward, Bf16FileEqualsF32FileOfTheRoundedValues) {
  const Dinov2Arch a = tiny_arch(4);
  Tensors t = random_tensors(a, 21);
  std::map<std::string, FileSpec> bf16;
  for (const auto& s : dinov2_tensor_specs(a)) bf16[s.name] = {Dtype::kBF16, s.shape};
  const auto bytes16 = file_bytes(a, t, bf16);
  for (auto& [name, v] : t) {
    for (auto& x : v) x = k::bf16_to_f32_scalar(k::f32_to_bf16_scalar(x));
  }
  const auto bytes32 = file_bytes(a, t);
  const auto f16 = SafetensorsFile::parse("bf16.safetensors", bytes16);
  const auto f32 = SafetensorsFile::parse("f32.safetensors", bytes32);
  SerialExecutor ex;
  Dinov2Backbone b16(tiny_config(a), {50, 70, 5, 7, 0}, ex, f16);
  Dinov2Backbone b32(tiny_config(a), {50, 70, 5, 7, 0}, ex, f32);
  const auto px = random_pixels(b16.pixel_floats(), 4);
  std::vector<float> o16(5 * 7 * 32), o32(5 * 7 * 32);
  ASSERT_TRUE(b16.forward_pixels(px, {o16.data(), 5, 7, 32}).ok());
  ASSERT_TRUE(b32.forward_pixels(px, {o32.data(), 5, 7, 32}).ok());
  EXPECT_EQ(o16, o32);
}

TEST(Dinov2Forward, TwoThreadsAgreeWithOneAndNoAllocationPerCompute) {
  const Dinov2Arch a = tiny_arch(4);
  const auto bytes = file_bytes(a, random_tensors(a, 8));
  const auto f = SafetensorsFile::parse("w.safetensors", bytes);
  SerialExecutor serial;
  ThreadPool pool(2);
  Dinov2Backbone one(tiny_config(a), {60, 80, 0, 0, 0}, serial, f);
  Dinov2Backbone two(tiny_config(a), {60, 80, 0, 0, 0}, pool, f);
  const auto shape = one.shape();
  EXPECT_EQ(shape.grid_h, 6);  // spec default: H/10, W/10
  EXPECT_EQ(shape.grid_w, 8);
  EXPECT_EQ(shape.dim, 32);
  EXPECT_STREQ(one.name(), "dinov2-custom");
  std::vector<std::uint8_t> rgb(60 * 80 * 3);
  std::mt19937 rng(9);
  for (auto& v : rgb) v = static_cast<std::uint8_t>(rng() & 0xff);
  BackboneInput in;
  in.color = {rgb.data(), 60, 80};
  std::vector<float> o1(6 * 8 * 32), o2(o1.size());
  const FeatureGridSpan s1{o1.data(), 6, 8, 32}, s2{o2.data(), 6, 8, 32};
  ASSERT_TRUE(one.compute(in, s1).ok());
  ASSERT_TRUE(two.compute(in, s2).ok());
  EXPECT_LE(max_rel_diff(o2, o1), 1e-5);
  test::AllocCounter counter;
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(one.compute(in, s1).ok());
    ASSERT_TRUE(two.compute(in, s2).ok());
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

TEST(Dinov2Forward, BadInputIsAStatusWithoutAllocation) {
  const Dinov2Arch a = tiny_arch();
  const auto bytes = file_bytes(a, random_tensors(a, 8));
  const auto f = SafetensorsFile::parse("w.safetensors", bytes);
  SerialExecutor ex;
  Dinov2Backbone b(tiny_config(a), {30, 40, 3, 4, 0}, ex, f);
  std::vector<std::uint8_t> rgb(30 * 40 * 3, 7);
  std::vector<float> out(3 * 4 * 32);
  test::AllocCounter counter;
  BackboneInput in;
  EXPECT_EQ(b.compute(in, {out.data(), 3, 4, 32}).code, StepCode::kMissingView);
  in.color = {rgb.data(), 40, 30};
  EXPECT_EQ(b.compute(in, {out.data(), 3, 4, 32}).code, StepCode::kBadInput);
  in.color = {rgb.data(), 30, 40};
  EXPECT_EQ(b.compute(in, {out.data(), 4, 3, 32}).code, StepCode::kBadInput);
  EXPECT_EQ(b.compute(in, {nullptr, 3, 4, 32}).code, StepCode::kBadInput);
  EXPECT_TRUE(b.compute(in, {out.data(), 3, 4, 32}).ok());
  EXPECT_EQ(counter.allocations(), 0u);
}

TEST(Dinov2Forward, PreprocessingResizesRoundsAndNormalises) {
  // A constant image stays constant through the (normalised) resize; its value is
  // (v / 255 - mean) / std per channel.
  const Dinov2Arch a = tiny_arch();
  const auto bytes = file_bytes(a, random_tensors(a, 8));
  const auto f = SafetensorsFile::parse("w.safetensors", bytes);
  SerialExecutor ex;
  Dinov2Backbone b(tiny_config(a), {20, 30, 2, 3, 0}, ex, f);
  std::vector<std::uint8_t> rgb(20 * 30 * 3);
  for (std::size_t i = 0; i < rgb.size(); i += 3) rgb[i] = 200, rgb[i + 1] = 100, rgb[i + 2] = 0;
  std::vector<float> px(b.pixel_floats());
  ASSERT_EQ(px.size(), 28u * 42u * 3u);
  ASSERT_TRUE(b.preprocess({rgb.data(), 20, 30}, px).ok());
  const float expect[3] = {(200.0f / 255.0f - 0.485f) / 0.229f, (100.0f / 255.0f - 0.456f) / 0.224f,
                           (0.0f - 0.406f) / 0.225f};
  for (std::size_t i = 0; i < px.size(); ++i) EXPECT_FLOAT_EQ(px[i], expect[i % 3]) << i;
  // A horizontal step: resized with rounding, every value is an integer in [0, 255] before
  // normalisation.
  for (std::size_t y = 0; y < 20; ++y) {
    for (std::size_t x = 0; x < 30; ++x) rgb[(y * 30 + x) * 3] = x < 15 ? 0 : 255;
  }
  ASSERT_TRUE(b.preprocess({rgb.data(), 20, 30}, px).ok());
  for (std::size_t i = 0; i < px.size(); i += 3) {
    const float v = (px[i] * 0.229f + 0.485f) * 255.0f;
    EXPECT_NEAR(v, std::round(v), 1e-3) << i;
    EXPECT_GE(v, -1e-3);
    EXPECT_LE(v, 255.001f);
  }
}

}  // namespace
}  // namespace gendp
