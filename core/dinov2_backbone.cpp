#include "core/dinov2_backbone.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "core/init_error.h"
#include "kernels/activations.h"
#include "kernels/bicubic_resize.h"
#include "kernels/gemm.h"
#include "kernels/norm.h"
#include "kernels/scratch_align.h"

namespace gendp {

namespace {

namespace k = kernels;

// Attention runs over blocks of this many query rows per head, so one block's scores
// (rows × T floats, ~300 KB for T = 769) stay in L2 between the score GEMM, the softmax
// and the P·v GEMM that packs them.
constexpr std::size_t kAttentionRows = 96;

constexpr float kMean[3] = {0.485f, 0.456f, 0.406f};  // ImageNet (spec §2)
constexpr float kStd[3] = {0.229f, 0.224f, 0.225f};

// Runs f(part) for part in [0, parts) over the executor; part indexes the per-thread
// scratch slot (the executor calls disjoint ranges concurrently).
template <class F>
void for_parts(Executor& ex, int parts, F&& f) {
  auto body = [&f](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) f(static_cast<int>(i));
  };
  ex.parallel_for(parts, 1, body);
}

// y (rows × out, ldy) = x (rows × in, ldx) · W^T + b through the packed / dot GEMM.
bool linear_rows(std::size_t rows, std::size_t in, std::size_t out, const float* x, std::size_t ldx,
                 const float* w, const float* b, float* y, std::size_t ldy,
                 std::span<float> scratch) {
  if (rows == 0) return true;
  for (std::size_t r = 0; r < rows; ++r) std::memcpy(y + r * ldy, b, out * sizeof(float));
  k::GemmArgs g;
  g.m = rows;
  g.n = out;
  g.k = in;
  g.a = x;
  g.lda = ldx;
  g.b = w;
  g.ldb = in;
  g.trans_b = true;
  g.c = y;
  g.ldc = ldy;
  g.beta = 1.0f;
  return k::gemm(g, scratch);
}

// x += ls ⊙ y over rows × dim.
void add_scaled(std::size_t rows, std::size_t dim, const float* ls, const float* y, float* x) {
  for (std::size_t r = 0; r < rows; ++r) {
    float* xr = x + r * dim;
    const float* yr = y + r * dim;
    for (std::size_t c = 0; c < dim; ++c) xr[c] += ls[c] * yr[c];
  }
}

// SwiGLU: h[j] = silu(h[j]) · h[hidden + j] for each row of width 2·hidden, in place in the
// first half.
void swiglu_rows(std::size_t rows, std::size_t hidden, float* h) {
  for (std::size_t r = 0; r < rows; ++r) {
    float* a = h + r * 2 * hidden;
    const float* g = a + hidden;
    for (std::size_t j = 0; j < hidden; ++j) a[j] = a[j] / (1.0f + std::exp(-a[j])) * g[j];
  }
}

}  // namespace

Dinov2Backbone::Dinov2Backbone(const Dinov2Config& cfg, BackboneShape view, Executor& executor)
    : exec_(&executor) {
  cfg.validate();
  const std::string repo = dinov2_hf_repo(cfg.size, cfg.registers);
  const SafetensorsFile file = open_dinov2_weights(cfg.weights_path(), repo);
  shape_ = view;
  init(cfg, file, repo);
}

Dinov2Backbone::Dinov2Backbone(const Dinov2Config& cfg, BackboneShape view, Executor& executor,
                               const SafetensorsFile& weights)
    : shape_(view), exec_(&executor) {
  cfg.validate();
  init(cfg, weights, dinov2_hf_repo(cfg.size, cfg.registers));
}

std::size_t Dinov2Backbone::pixel_floats() const {
  return static_cast<std::size_t>(grid_.input_h) * grid_.input_w * 3;
}

void Dinov2Backbone::init(const Dinov2Config& cfg, const SafetensorsFile& weights,
                          const std::string& repo) {
  arch_ = cfg.arch();
  round_u8_ = cfg.round_resized_to_u8;
  if (shape_.image_h <= 0 || shape_.image_w <= 0) {
    throw InitError("dinov2: view size must be positive, got " + std::to_string(shape_.image_h) +
                    " x " + std::to_string(shape_.image_w));
  }
  if (shape_.grid_h == 0 && shape_.grid_w == 0) {
    shape_ = default_backbone_shape(shape_.image_h, shape_.image_w, 0);
  }
  grid_ = dinov2_grid(shape_.grid_h, shape_.grid_w, arch_.patch);
  shape_.dim = arch_.dim;
  name_ = cfg.custom_arch ? "dinov2-custom" : dinov2_model_label(cfg.size, cfg.registers);
  parts_ = std::max(1, exec_->threads());

  const std::size_t D = arch_.dim, R = arch_.registers, P = arch_.patch;
  const std::size_t N = static_cast<std::size_t>(grid_.grid_h) * grid_.grid_w;
  const std::size_t T = 1 + R + N, Kp = 3 * P * P, d = arch_.head_dim();
  const std::size_t Hm = arch_.mlp_hidden, fc1_rows = arch_.swiglu ? 2 * Hm : Hm;
  const std::size_t IH = grid_.input_h, IW = grid_.input_w;
  const std::size_t H = shape_.image_h, W = shape_.image_w, G = arch_.pos_grid;
  tokens_ = T;

  // The largest GEMM packing need of any stage (row ranges only shrink m).
  gemm_floats_ = 0;
  const std::array<std::array<std::size_t, 3>, 7> gemm_shapes = {
      {{N, D, Kp},
       {T, 3 * D, D},
       {std::min(T, kAttentionRows), T, d},
       {std::min(T, kAttentionRows), d, T},
       {T, D, D},
       {T, fc1_rows, D},
       {T, D, Hm}}};
  for (const auto& s : gemm_shapes) {
    gemm_floats_ = std::max(gemm_floats_, k::gemm_scratch_floats(s[0], s[1], s[2]));
  }
  // Per thread: one row block's scores, then the GEMM scratch, each 64-byte aligned.
  score_floats_ = k::round_up(std::min(T, kAttentionRows) * T, k::kScratchAlignFloats);
  thread_floats_ = score_floats_ + k::round_up(gemm_floats_, k::kScratchAlignFloats);

  weight_buffers_ = std::make_unique<Dinov2WeightBuffers>(arch_, plan_);
  ArenaPlan& p = plan_;
  h_.tok0 = p.persistent_array<float>("dinov2.tok0", D);
  h_.pos_patch = p.persistent_array<float>("dinov2.pos_patch", N * D);
  const std::size_t ty = k::resample_max_taps(H, IH, k::ResampleFilter::kTriangle);
  const std::size_t tx = k::resample_max_taps(W, IW, k::ResampleFilter::kTriangle);
  h_.ry_start = p.persistent_array<std::int32_t>("dinov2.resize_y_start", IH);
  h_.ry_count = p.persistent_array<std::int32_t>("dinov2.resize_y_count", IH);
  h_.ry_w = p.persistent_array<float>("dinov2.resize_y_w", IH * ty);
  h_.rx_start = p.persistent_array<std::int32_t>("dinov2.resize_x_start", IW);
  h_.rx_count = p.persistent_array<std::int32_t>("dinov2.resize_x_count", IW);
  h_.rx_w = p.persistent_array<float>("dinov2.resize_x_w", IW * tx);

  // Op 0 is init (the raw position table and its interpolation); ops 1.. are compute().
  const std::size_t gh = grid_.grid_h, gw = grid_.grid_w;
  const std::size_t pty = k::resample_max_taps(G, gh, k::ResampleFilter::kCubic);
  const std::size_t ptx = k::resample_max_taps(G, gw, k::ResampleFilter::kCubic);
  h_.pos_raw =
      p.scratch_array<float>("dinov2.init.pos_raw", weight_buffers_->pos_raw_floats(), 0, 0);
  h_.pos_tmp = p.scratch_array<float>("dinov2.init.pos_tmp", G * gw * D, 0, 0);
  h_.pos_tables =
      p.scratch_array<float>("dinov2.init.pos_tables", 2 * (gh + gw) + gh * pty + gw * ptx, 0, 0);
  // 1 resize, 2 patchify, 3 patch GEMM, 4 blocks, 5 final LayerNorm.
  h_.src = p.scratch_array<float>("dinov2.image_f32", H * W * 3, 1, 1);
  h_.resize_tmp =
      p.scratch_array<float>("dinov2.resize_tmp", k::resample_aa_tmp_floats(H, IW, 3), 1, 1);
  h_.pixels = p.scratch_array<float>("dinov2.pixels", IH * IW * 3, 1, 2);
  h_.im2col = p.scratch_array<float>("dinov2.im2col", N * Kp, 2, 3);
  h_.x = p.scratch_array<float>("dinov2.x", T * D, 3, 5);
  h_.xn = p.scratch_array<float>("dinov2.xn", T * D, 4, 4);
  h_.qkv = p.scratch_array<float>("dinov2.qkv", T * 3 * D, 4, 4);
  h_.ao = p.scratch_array<float>("dinov2.attn_out", T * D, 4, 4);
  h_.hid = p.scratch_array<float>("dinov2.mlp_hidden", T * fc1_rows, 4, 4);
  h_.thread_scratch =
      p.scratch_array<float>("dinov2.thread_scratch", thread_floats_ * parts_, 3, 4);
  p.freeze();
  arena_ = std::make_unique<Arena>(p);
  const Arena& a = *arena_;

  auto pos_raw = a.view<float>(h_.pos_raw);
  weight_buffers_->load(weights, repo, a, pos_raw);
  params_ = weight_buffers_->params(a);

  // Image resize tables (fixed for this view size).
  auto plan_axis = [&](std::size_t in, std::size_t out, std::size_t taps, BufferHandle s,
                       BufferHandle c, BufferHandle w) {
    auto st = a.view<std::int32_t>(s), ct = a.view<std::int32_t>(c);
    auto wt = a.view<float>(w);
    k::resample_axis_plan(in, out, k::ResampleFilter::kTriangle, taps, st.data(), ct.data(),
                          wt.data());
    return k::ResampleAxis{in, out, taps, st.data(), ct.data(), wt.data()};
  };
  axis_y_ = plan_axis(H, IH, ty, h_.ry_start, h_.ry_count, h_.ry_w);
  axis_x_ = plan_axis(W, IW, tx, h_.rx_start, h_.rx_count, h_.rx_w);

  tok0_ = a.view<float>(h_.tok0).data();
  pos_patch_ = a.view<float>(h_.pos_patch).data();
  init_position_table(pos_raw, cfg.interpolation());

  src_ = a.view<float>(h_.src).data();
  resize_tmp_ = a.view<float>(h_.resize_tmp).data();
  pixels_ = a.view<float>(h_.pixels).data();
  im2col_ = a.view<float>(h_.im2col).data();
  x_ = a.view<float>(h_.x).data();
  xn_ = a.view<float>(h_.xn).data();
  qkv_ = a.view<float>(h_.qkv).data();
  ao_ = a.view<float>(h_.ao).data();
  hid_ = a.view<float>(h_.hid).data();
  thread_scratch_ = a.view<float>(h_.thread_scratch).data();
}

void Dinov2Backbone::init_position_table(std::span<float> pos_raw, PosEmbedInterpolation mode) {
  const std::size_t D = arch_.dim, G = arch_.pos_grid;
  const std::size_t gh = grid_.grid_h, gw = grid_.grid_w;
  for (std::size_t c = 0; c < D; ++c) tok0_[c] = params_.cls[c] + pos_raw[c];
  const float* patch_pos = pos_raw.data() + D;  // G × G × D, channel fastest
  bool ok = false;
  if (mode == PosEmbedInterpolation::kBicubicAntialias) {
    const std::size_t ty = k::resample_max_taps(G, gh, k::ResampleFilter::kCubic);
    const std::size_t tx = k::resample_max_taps(G, gw, k::ResampleFilter::kCubic);
    float* tables = arena_->view<float>(h_.pos_tables).data();
    auto* ys = reinterpret_cast<std::int32_t*>(tables);
    auto* yc = ys + gh;
    auto* xs = yc + gh;
    auto* xc = xs + gw;
    float* yw = reinterpret_cast<float*>(xc + gw);
    float* xw = yw + gh * ty;
    ok = k::resample_axis_plan(G, gh, k::ResampleFilter::kCubic, ty, ys, yc, yw) &&
         k::resample_axis_plan(G, gw, k::ResampleFilter::kCubic, tx, xs, xc, xw);
    const k::ResampleAxis ay{G, gh, ty, ys, yc, yw}, ax{G, gw, tx, xs, xc, xw};
    ok = ok &&
         k::resample_aa(ay, ax, D, patch_pos, arena_->view<float>(h_.pos_tmp).data(), pos_patch_);
  } else {
    float sh = k::bicubic_scale(G, gh), sw = k::bicubic_scale(G, gw);
    if (mode == PosEmbedInterpolation::kBicubicOffset) {
      // torch uses 1 / scale_factor when scale_factor = (n + 0.1) / G is given.
      sh = static_cast<float>(1.0 / ((static_cast<double>(gh) + 0.1) / static_cast<double>(G)));
      sw = static_cast<float>(1.0 / ((static_cast<double>(gw) + 0.1) / static_cast<double>(G)));
    }
    ok = k::bicubic_resize(D, G, G, patch_pos, gh, gw, sh, sw, pos_patch_);
  }
  if (!ok) throw InitError("dinov2: position embedding interpolation failed");
  // Fold the patch-embedding conv bias in: every patch row starts as pos + bias.
  for (std::size_t i = 0; i < gh * gw; ++i) {
    for (std::size_t c = 0; c < D; ++c) pos_patch_[i * D + c] += params_.patch_b[c];
  }
}

StepStatus Dinov2Backbone::preprocess(const ColorImageView& image, std::span<float> pixels) {
  if (!image.rgb) return {StepCode::kMissingView, "dinov2: no color image"};
  if (image.height != shape_.image_h || image.width != shape_.image_w) {
    return {StepCode::kBadInput, "dinov2: color image size differs from the configured view"};
  }
  if (pixels.size() != pixel_floats()) {
    return {StepCode::kBadInput, "dinov2: pixel buffer size"};
  }
  const std::size_t n = static_cast<std::size_t>(image.height) * image.width * 3;
  for (std::size_t i = 0; i < n; ++i) src_[i] = static_cast<float>(image.rgb[i]);
  if (!k::resample_aa(axis_y_, axis_x_, 3, src_, resize_tmp_, pixels.data())) {
    return {StepCode::kBadInput, "dinov2: resize failed"};
  }
  const std::size_t m = pixels.size() / 3;
  float* px = pixels.data();
  for (std::size_t i = 0; i < m; ++i) {
    for (int c = 0; c < 3; ++c) {
      float v = px[i * 3 + c];
      if (round_u8_) v = k::round_to_u8(v);
      // ToTensor (v / 255) then Normalize ((x - mean) / std), in float as torchvision does.
      px[i * 3 + c] = (v / 255.0f - kMean[c]) / kStd[c];
    }
  }
  return StepStatus::success();
}

StepStatus Dinov2Backbone::compute(const BackboneInput& in, FeatureGridSpan out) {
  const StepStatus s = preprocess(in.color, {pixels_, pixel_floats()});
  if (!s.ok()) return s;
  return forward_pixels({pixels_, pixel_floats()}, out);
}

StepStatus Dinov2Backbone::forward_pixels(std::span<const float> pixels, FeatureGridSpan out) {
  if (pixels.size() != pixel_floats() || !pixels.data()) {
    return {StepCode::kBadInput, "dinov2: pixel buffer size"};
  }
  if (!out.data || out.h != grid_.grid_h || out.w != grid_.grid_w || out.dim != arch_.dim) {
    return {StepCode::kBadInput, "dinov2: output grid shape differs from shape()"};
  }
  const std::size_t D = arch_.dim, R = arch_.registers, P = arch_.patch;
  const std::size_t gw = grid_.grid_w, N = static_cast<std::size_t>(grid_.grid_h) * gw;
  const std::size_t T = tokens_, Kp = 3 * P * P, IW = grid_.input_w;
  const std::size_t H = arch_.heads, d = arch_.head_dim(), Hm = arch_.mlp_hidden;
  const std::size_t fc1_rows = arch_.swiglu ? 2 * Hm : Hm, D3 = 3 * D;
  const float eps = arch_.ln_eps;
  const int parts = parts_;
  bool ok = true;  // GEMM argument failures would be planning bugs; reported, never thrown
  bool part_ok[64];
  const int slots = std::min(parts, 64);
  for (int i = 0; i < slots; ++i) part_ok[i] = true;

  auto scores_of = [&](int part) { return thread_scratch_ + part * thread_floats_; };
  auto gemm_of = [&](int part) {
    return std::span<float>(scores_of(part) + score_floats_, gemm_floats_);
  };
  auto rows_of = [&](std::size_t n, int part, std::size_t* b, std::size_t* e) {
    std::int64_t bb = 0, ee = 0;
    chunk_range(static_cast<std::int64_t>(n), parts, part, &bb, &ee);
    *b = static_cast<std::size_t>(bb);
    *e = static_cast<std::size_t>(ee);
  };

  // im2col: patch p = (gy, gx) -> row p, columns (c, ky, kx) as the conv weight flattens.
  for_parts(*exec_, parts, [&](int part) {
    std::size_t b, e;
    rows_of(N, part, &b, &e);
    for (std::size_t pi = b; pi < e; ++pi) {
      const std::size_t gy = pi / gw, gx = pi % gw;
      float* row = im2col_ + pi * Kp;
      for (std::size_t ky = 0; ky < P; ++ky) {
        const float* src = pixels.data() + ((gy * P + ky) * IW + gx * P) * 3;
        for (std::size_t kx = 0; kx < P; ++kx) {
          for (std::size_t c = 0; c < 3; ++c) row[(c * P + ky) * P + kx] = src[kx * 3 + c];
        }
      }
    }
  });
  // Tokens: CLS + pos, registers, then patches = pos + bias + conv.
  std::memcpy(x_, tok0_, D * sizeof(float));
  if (R > 0) std::memcpy(x_ + D, params_.registers, R * D * sizeof(float));
  std::memcpy(x_ + (1 + R) * D, pos_patch_, N * D * sizeof(float));
  for_parts(*exec_, parts, [&](int part) {
    std::size_t b, e;
    rows_of(N, part, &b, &e);
    if (b == e) return;
    k::GemmArgs g;
    g.m = e - b;
    g.n = D;
    g.k = Kp;
    g.a = im2col_ + b * Kp;
    g.lda = Kp;
    g.b = params_.patch_w;
    g.ldb = Kp;
    g.trans_b = true;
    g.c = x_ + (1 + R + b) * D;
    g.ldc = D;
    g.beta = 1.0f;
    if (!k::gemm(g, gemm_of(part))) part_ok[part % 64] = false;
  });

  for (const Dinov2BlockParams& blk : params_.blocks) {
    // LN1 and qkv, per token range.
    for_parts(*exec_, parts, [&](int part) {
      std::size_t b, e;
      rows_of(T, part, &b, &e);
      if (b == e) return;
      k::layer_norm(e - b, D, x_ + b * D, blk.norm1_w, blk.norm1_b, xn_ + b * D, eps);
      if (!linear_rows(e - b, D, D3, xn_ + b * D, D, blk.qkv_w, blk.qkv_b, qkv_ + b * D3, D3,
                       gemm_of(part))) {
        part_ok[part % 64] = false;
      }
    });
    // Attention, per head range: S = q_h k_h^T (scale folded into q), softmax, S v_h.
    for_parts(*exec_, parts, [&](int part) {
      std::size_t hb, he;
      rows_of(H, part, &hb, &he);
      float* S = scores_of(part);
      for (std::size_t h = hb; h < he; ++h) {
        for (std::size_t r0 = 0; r0 < T; r0 += kAttentionRows) {
          const std::size_t rows = std::min(kAttentionRows, T - r0);
          k::GemmArgs g;
          g.m = rows;
          g.n = T;
          g.k = d;
          g.a = qkv_ + r0 * D3 + h * d;
          g.lda = D3;
          g.b = qkv_ + D + h * d;
          g.ldb = D3;
          g.trans_b = true;
          g.c = S;
          g.ldc = T;
          bool good = k::gemm(g, gemm_of(part));
          k::softmax_rows_inplace(rows, T, S);
          k::GemmArgs pv;
          pv.m = rows;
          pv.n = d;
          pv.k = T;
          pv.a = S;
          pv.lda = T;
          pv.b = qkv_ + 2 * D + h * d;
          pv.ldb = D3;
          pv.c = ao_ + r0 * D + h * d;
          pv.ldc = D;
          good = good && k::gemm(pv, gemm_of(part));
          if (!good) part_ok[part % 64] = false;
        }
      }
    });
    // Projection, residual, LN2, MLP, residual: all row-local.
    for_parts(*exec_, parts, [&](int part) {
      std::size_t b, e;
      rows_of(T, part, &b, &e);
      if (b == e) return;
      const std::size_t n = e - b;
      float* xr = x_ + b * D;
      float* xnr = xn_ + b * D;
      float* hr = hid_ + b * fc1_rows;
      const auto scratch = gemm_of(part);
      bool good = linear_rows(n, D, D, ao_ + b * D, D, blk.proj_w, blk.proj_b, xnr, D, scratch);
      add_scaled(n, D, blk.ls1, xnr, xr);
      k::layer_norm(n, D, xr, blk.norm2_w, blk.norm2_b, xnr, eps);
      good =
          good && linear_rows(n, D, fc1_rows, xnr, D, blk.fc1_w, blk.fc1_b, hr, fc1_rows, scratch);
      if (arch_.swiglu) {
        swiglu_rows(n, Hm, hr);
      } else {
        k::gelu_inplace(hr, n * Hm);
      }
      good = good && linear_rows(n, Hm, D, hr, fc1_rows, blk.fc2_w, blk.fc2_b, xnr, D, scratch);
      add_scaled(n, D, blk.ls2, xnr, xr);
      if (!good) part_ok[part % 64] = false;
    });
  }
  // Final LayerNorm of the patch rows, straight into the (h, w, D) grid.
  for_parts(*exec_, parts, [&](int part) {
    std::size_t b, e;
    rows_of(N, part, &b, &e);
    if (b == e) return;
    k::layer_norm(e - b, D, x_ + (1 + R + b) * D, params_.ln_w, params_.ln_b, out.data + b * D,
                  eps);
  });
  for (int i = 0; i < slots; ++i) ok = ok && part_ok[i];
  if (!ok) return {StepCode::kBadInput, "dinov2: GEMM rejected its arguments (planning bug)"};
  return StepStatus::success();
}

}  // namespace gendp
