#include "core/conditional_unet1d.h"

#include <algorithm>
#include <cstring>

#include "kernels/activations.h"
#include "kernels/conv1d_packed.h"
#include "kernels/gemm.h"
#include "kernels/linear.h"
#include "kernels/norm.h"
#include "kernels/sinusoidal_embedding.h"

namespace gendp {
namespace {

namespace k = kernels;

// Convs with fewer multiply-adds than this run on the caller: waking a worker (a futex
// round trip, tens of µs in this VM, far more while other jobs hold the other core) costs
// more than it saves. With conv1d_packed a 1.3 M-MAC conv (the cpu preset's largest) takes
// ~20 µs, and splitting the cpu preset's convs measured slower on 2 threads than none
// (p50 16-19 ms vs 13 ms, load ~2.5): only the paper preset's wide convs are split.
constexpr double kParallelMinMacs = 2'000'000;
// Outputs up to this long take conv1d_packed (its register tile covers 8 outputs at a time
// and re-reads the weights per tile; the horizon-16 U-Net needs at most 2 tiles).
constexpr std::size_t kPackedMaxOut = 32;

double conv_macs(const k::Conv1dShape& s) {
  return static_cast<double>(s.out_channels) * s.in_channels * s.kernel * k::conv1d_out_length(s);
}

}  // namespace

ConditionalUnet1D::ConvBlock ConditionalUnet1D::conv_block(const PolicyWeights& w,
                                                           const std::string& p, int cin, int cout,
                                                           int kernel, int length) {
  ConvBlock c;
  c.conv.w = w.data(p + "block.0.weight");
  c.conv.b = w.data(p + "block.0.bias");
  c.conv.shape =
      k::conv1d_same_shape(static_cast<std::size_t>(cin), static_cast<std::size_t>(cout),
                           static_cast<std::size_t>(length), static_cast<std::size_t>(kernel));
  c.gamma = w.data(p + "block.1.weight");
  c.beta = w.data(p + "block.1.bias");
  note_conv(c.conv.shape);
  pack(c.conv);
  return c;
}

ConditionalUnet1D::ResBlock ConditionalUnet1D::res_block(const PolicyWeights& w,
                                                         const std::string& p, int cin, int cout,
                                                         int length) {
  ResBlock r;
  const int kernel = config_.unet.kernel_size;
  r.b0 = conv_block(w, p + "blocks.0.", cin, cout, kernel, length);
  r.b1 = conv_block(w, p + "blocks.1.", cout, cout, kernel, length);
  r.cond_w = w.data(p + "cond_encoder.1.weight");
  r.cond_b = w.data(p + "cond_encoder.1.bias");
  r.film_offset = film_total_;
  film_total_ += static_cast<std::size_t>(config_.unet.cond_predict_scale ? 2 * cout : cout);
  r.has_residual = cin != cout;
  if (r.has_residual) {
    r.residual.w = w.data(p + "residual_conv.weight");
    r.residual.b = w.data(p + "residual_conv.bias");
    r.residual.shape =
        k::conv1x1_shape(static_cast<std::size_t>(cin), static_cast<std::size_t>(cout),
                         static_cast<std::size_t>(length));
    note_conv(r.residual.shape);
    pack(r.residual);
  }
  r.cin = cin;
  r.cout = cout;
  r.length = length;
  max_act_ = std::max(
      max_act_, static_cast<std::size_t>(std::max(cin, cout)) * static_cast<std::size_t>(length));
  return r;
}

void ConditionalUnet1D::note_conv(const k::Conv1dShape& s) {
  // The largest scratch any chunk of any split (or the whole conv) can need.
  for (std::size_t parts = 1; parts <= 16; ++parts) {
    k::Conv1dShape part = s;
    part.out_channels = (s.out_channels + parts - 1) / parts;
    scratch_floats_ = std::max(scratch_floats_, k::conv1d_scratch_floats(part));
  }
  max_act_ = std::max(max_act_, s.out_channels * k::conv1d_out_length(s));
  scratch_floats_ = std::max(scratch_floats_, k::conv1d_packed_scratch_floats(s));
}

void ConditionalUnet1D::pack(Conv& c) {
  if (k::conv1d_out_length(c.shape) > kPackedMaxOut) return;
  c.packed = true;
  c.packed_offset = packed_weights_.size();
  packed_weights_.resize(packed_weights_.size() + k::conv1d_packed_weight_floats(c.shape));
  k::conv1d_pack_weights(c.shape, c.w, packed_weights_.data() + c.packed_offset);
}

ConditionalUnet1D::ConditionalUnet1D(const PolicyConfig& config, const PolicyWeights& w,
                                     const std::string& prefix)
    : config_(config) {
  const auto& u = config.unet;
  levels_ = static_cast<int>(u.down_dims.size());
  const int d = u.step_embed_dim;
  step_w1_ = w.data(prefix + "diffusion_step_encoder.1.weight");
  step_b1_ = w.data(prefix + "diffusion_step_encoder.1.bias");
  step_w3_ = w.data(prefix + "diffusion_step_encoder.3.weight");
  step_b3_ = w.data(prefix + "diffusion_step_encoder.3.bias");
  scratch_floats_ = std::max(
      {k::linear_scratch_floats(1, static_cast<std::size_t>(d), static_cast<std::size_t>(4 * d)),
       k::linear_scratch_floats(1, static_cast<std::size_t>(4 * d), static_cast<std::size_t>(d))});

  std::vector<int> all{config.action_dim()};
  all.insert(all.end(), u.down_dims.begin(), u.down_dims.end());
  int length = config.horizon;
  for (int i = 0; i < levels_; ++i) {
    const std::string p = prefix + "down_modules." + std::to_string(i) + ".";
    down_res_.push_back(res_block(w, p + "0.", all[i], all[i + 1], length));
    down_res_.push_back(res_block(w, p + "1.", all[i + 1], all[i + 1], length));
    if (i < levels_ - 1) {
      Conv c;
      c.w = w.data(p + "2.conv.weight");
      c.b = w.data(p + "2.conv.bias");
      c.shape = k::conv1d_downsample_shape(static_cast<std::size_t>(all[i + 1]),
                                           static_cast<std::size_t>(length));
      note_conv(c.shape);
      pack(c);
      downsample_.push_back(c);
      length /= 2;
    }
  }
  const int mid = all.back();
  mid_[0] = res_block(w, prefix + "mid_modules.0.", mid, mid, length);
  mid_[1] = res_block(w, prefix + "mid_modules.1.", mid, mid, length);
  for (int uix = 0; uix < levels_ - 1; ++uix) {
    const int i = levels_ - 1 - uix;
    const std::string p = prefix + "up_modules." + std::to_string(uix) + ".";
    up_res_.push_back(res_block(w, p + "0.", 2 * all[i + 1], all[i], length));
    up_res_.push_back(res_block(w, p + "1.", all[i], all[i], length));
    Up up;
    up.w = w.data(p + "2.conv.weight");
    up.b = w.data(p + "2.conv.bias");
    up.shape = k::conv_transpose1d_upsample_shape(static_cast<std::size_t>(all[i]),
                                                  static_cast<std::size_t>(length));
    scratch_floats_ = std::max(scratch_floats_, k::conv_transpose1d_scratch_floats(up.shape));
    upsample_.push_back(up);
    length *= 2;
    max_act_ =
        std::max(max_act_, static_cast<std::size_t>(all[i]) * static_cast<std::size_t>(length));
  }
  const int start = u.down_dims.front();
  final_block_ = conv_block(w, prefix + "final_conv.0.", start, start, u.kernel_size, length);
  final_conv_.w = w.data(prefix + "final_conv.1.weight");
  final_conv_.b = w.data(prefix + "final_conv.1.bias");
  final_conv_.shape = k::conv1x1_shape(static_cast<std::size_t>(start),
                                       static_cast<std::size_t>(config.action_dim()),
                                       static_cast<std::size_t>(length));
  note_conv(final_conv_.shape);
  pack(final_conv_);

  for (const auto& r : down_res_) all_res_.push_back(&r);
  all_res_.push_back(&mid_[0]);
  all_res_.push_back(&mid_[1]);
  for (const auto& r : up_res_) all_res_.push_back(&r);
  for (const ResBlock* r : all_res_) {
    // The FiLM GEMMs over the step and the global part of cond (film_gemm).
    scratch_floats_ = std::max(
        scratch_floats_,
        k::gemm_scratch_floats(
            1, static_cast<std::size_t>(config_.unet.cond_predict_scale ? 2 * r->cout : r->cout),
            static_cast<std::size_t>(config.cond_dim())));
  }
}

ConditionalUnet1D::Plan ConditionalUnet1D::plan(ArenaPlan& p, int threads, int first_op,
                                                int last_op) const {
  Plan h;
  const auto d = static_cast<std::size_t>(config_.unet.step_embed_dim);
  const auto cond = static_cast<std::size_t>(config_.cond_dim());
  h.cond = p.scratch_array<float>("unet_cond", cond, first_op, last_op);
  h.mish_cond = p.scratch_array<float>("unet_mish_cond", cond, first_op, last_op);
  h.step_sin = p.scratch_array<float>("unet_step_sinusoid", d, first_op, last_op);
  h.step_hidden = p.scratch_array<float>("unet_step_hidden", 4 * d, first_op, last_op);
  h.film = p.scratch_array<float>("unet_film", film_total_, first_op, last_op);
  h.film_global = p.scratch_array<float>("unet_film_global", film_total_, first_op, last_op);
  for (int i = 0; i < 5; ++i) {
    h.work.push_back(
        p.scratch_array<float>("unet_work" + std::to_string(i), max_act_, first_op, last_op));
  }
  int length = config_.horizon;
  for (int i = 0; i < levels_; ++i) {
    h.skips.push_back(p.scratch_array<float>(
        "unet_skip" + std::to_string(i),
        static_cast<std::size_t>(config_.unet.down_dims[static_cast<std::size_t>(i)]) *
            static_cast<std::size_t>(length),
        first_op, last_op));
    length /= 2;
  }
  for (int t = 0; t < threads; ++t) {
    h.scratch.push_back(p.scratch_array<float>("unet_scratch" + std::to_string(t),
                                               std::max<std::size_t>(scratch_floats_, 1), first_op,
                                               last_op));
  }
  return h;
}

ConditionalUnet1D::Buffers ConditionalUnet1D::bind(const Arena& a, const Plan& h) const {
  Buffers b;
  b.cond = a.view<float>(h.cond).data();
  b.mish_cond = a.view<float>(h.mish_cond).data();
  b.step_sin = a.view<float>(h.step_sin).data();
  b.step_hidden = a.view<float>(h.step_hidden).data();
  b.film = a.view<float>(h.film).data();
  b.film_global = a.view<float>(h.film_global).data();
  for (auto w : h.work) b.work.push_back(a.view<float>(w).data());
  for (auto s : h.skips) b.skips.push_back(a.view<float>(s).data());
  for (auto s : h.scratch) b.scratch.push_back(a.view<float>(s));
  return b;
}

void ConditionalUnet1D::run_conv(const Conv& c, const float* x, float* y, const Buffers& b,
                                 Executor& ex) const {
  const int threads = std::min<int>(ex.threads(), static_cast<int>(b.scratch.size()));
  const bool serial = threads <= 1 || conv_macs(c.shape) < kParallelMinMacs;
  if (c.packed) {
    const float* packed = packed_weights_.data() + c.packed_offset;
    if (serial) {
      k::conv1d_packed(c.shape, x, packed, c.b, y, b.scratch[0]);
      return;
    }
    // Split over whole weight panels; each output's sum is the same whichever chunk has it.
    const auto panels = static_cast<std::int64_t>(k::conv1d_packed_panels(c.shape));
    auto chunk = [&](std::int64_t begin, std::int64_t end) {
      for (std::int64_t t = begin; t < end; ++t) {
        std::int64_t p0, p1;
        chunk_range(panels, threads, static_cast<int>(t), &p0, &p1);
        k::conv1d_packed(c.shape, x, packed, c.b, y, b.scratch[static_cast<std::size_t>(t)],
                         static_cast<std::size_t>(p0), static_cast<std::size_t>(p1));
      }
    };
    ex.parallel_for(threads, 1, chunk);
    return;
  }
  if (serial) {
    k::conv1d(c.shape, x, c.w, c.b, y, b.scratch[0]);
    return;
  }
  const std::size_t lout = k::conv1d_out_length(c.shape);
  const std::size_t per_co = c.shape.in_channels * c.shape.kernel;
  auto chunk = [&](std::int64_t begin, std::int64_t end) {
    for (std::int64_t t = begin; t < end; ++t) {
      std::int64_t co0, co1;
      chunk_range(static_cast<std::int64_t>(c.shape.out_channels), threads, static_cast<int>(t),
                  &co0, &co1);
      if (co1 <= co0) continue;
      k::Conv1dShape part = c.shape;
      part.out_channels = static_cast<std::size_t>(co1 - co0);
      const auto o = static_cast<std::size_t>(co0);
      k::conv1d(part, x, c.w + o * per_co, c.b + o, y + o * lout,
                b.scratch[static_cast<std::size_t>(t)]);
    }
  };
  ex.parallel_for(threads, 1, chunk);
}

void ConditionalUnet1D::run_conv_block(const ConvBlock& c, const float* x, float* y,
                                       const Buffers& b, Executor& ex) const {
  run_conv(c.conv, x, y, b, ex);
  const std::size_t n = c.conv.shape.out_channels * k::conv1d_out_length(c.conv.shape);
  k::group_norm(static_cast<std::size_t>(config_.unet.n_groups), c.conv.shape.out_channels,
                k::conv1d_out_length(c.conv.shape), y, c.gamma, c.beta, y);
  k::mish_inplace(y, n);
}

void ConditionalUnet1D::run_res(const ResBlock& r, const float* x, float* y, float* h, float* tmp,
                                const Buffers& b, Executor& ex) const {
  const auto L = static_cast<std::size_t>(r.length);
  const auto C = static_cast<std::size_t>(r.cout);
  run_conv_block(r.b0, x, h, b, ex);
  const float* film = b.film + r.film_offset;
  if (config_.unet.cond_predict_scale) {
    for (std::size_t c = 0; c < C; ++c) {
      const float scale = film[c], bias = film[C + c];
      float* row = h + c * L;
      for (std::size_t l = 0; l < L; ++l) row[l] = scale * row[l] + bias;
    }
  } else {
    for (std::size_t c = 0; c < C; ++c) {
      float* row = h + c * L;
      for (std::size_t l = 0; l < L; ++l) row[l] = row[l] + film[c];
    }
  }
  run_conv_block(r.b1, h, y, b, ex);
  const float* res = x;
  if (r.has_residual) {
    run_conv(r.residual, x, tmp, b, ex);
    res = tmp;
  }
  for (std::size_t i = 0; i < C * L; ++i) y[i] = y[i] + res[i];
}

namespace {

// film (1 × out) += Mish(cond)[first, first + count) · W[:, first, first + count)^T, W the
// (out × cond_dim) FiLM weight read in place (the GEMM's dot path for one row).
bool film_gemm(std::size_t out, std::size_t cond_dim, std::size_t first, std::size_t count,
               const float* mish_cond, const float* w, float* film, std::span<float> scratch) {
  k::GemmArgs g;
  g.m = 1;
  g.n = out;
  g.k = count;
  g.a = mish_cond + first;
  g.lda = count;
  g.b = w + first;
  g.ldb = cond_dim;
  g.trans_b = true;
  g.c = film;
  g.ldc = out;
  g.beta = 1.0f;
  return k::gemm(g, scratch);
}

}  // namespace

void ConditionalUnet1D::predict(const float* x, float timestep, const float* global_cond,
                                const Buffers& b, float* eps, Executor& ex) const {
  prepare_global(global_cond, b, ex);
  predict_prepared(x, timestep, b, eps, ex);
}

void ConditionalUnet1D::prepare_global(const float* global_cond, const Buffers& b,
                                       Executor& ex) const {
  const auto d = static_cast<std::size_t>(config_.unet.step_embed_dim);
  const auto cond_dim = static_cast<std::size_t>(config_.cond_dim());
  std::memcpy(b.cond + d, global_cond, (cond_dim - d) * sizeof(float));
  k::mish(b.cond + d, b.mish_cond + d, cond_dim - d);
  const int threads = std::min<int>(ex.threads(), static_cast<int>(b.scratch.size()));
  const std::int64_t blocks = static_cast<std::int64_t>(all_res_.size());
  auto film = [&](std::int64_t begin, std::int64_t end) {
    for (std::int64_t t = begin; t < end; ++t) {
      std::int64_t i0, i1;
      chunk_range(blocks, threads, static_cast<int>(t), &i0, &i1);
      for (std::int64_t i = i0; i < i1; ++i) {
        const ResBlock& r = *all_res_[static_cast<std::size_t>(i)];
        const auto out =
            static_cast<std::size_t>(config_.unet.cond_predict_scale ? 2 * r.cout : r.cout);
        float* fg = b.film_global + r.film_offset;
        std::memcpy(fg, r.cond_b, out * sizeof(float));
        (void)film_gemm(out, cond_dim, d, cond_dim - d, b.mish_cond, r.cond_w, fg,
                        b.scratch[static_cast<std::size_t>(t)]);
      }
    }
  };
  if (threads > 1) {
    ex.parallel_for(threads, 1, film);
  } else {
    film(0, 1);
  }
}

void ConditionalUnet1D::predict_prepared(const float* x, float timestep, const Buffers& b,
                                         float* eps, Executor& ex) const {
  const auto d = static_cast<std::size_t>(config_.unet.step_embed_dim);
  const auto cond_dim = static_cast<std::size_t>(config_.cond_dim());
  // Step embedding, its Mish, and the step half of every FiLM linear (small: on the caller).
  k::sinusoidal_embedding(&timestep, 1, d, b.step_sin);
  k::linear(1, d, 4 * d, b.step_sin, step_w1_, step_b1_, b.step_hidden, b.scratch[0]);
  k::mish_inplace(b.step_hidden, 4 * d);
  k::linear(1, 4 * d, d, b.step_hidden, step_w3_, step_b3_, b.cond, b.scratch[0]);
  k::mish(b.cond, b.mish_cond, d);
  std::memcpy(b.film, b.film_global, film_total_ * sizeof(float));
  for (const ResBlock* r : all_res_) {
    const auto out =
        static_cast<std::size_t>(config_.unet.cond_predict_scale ? 2 * r->cout : r->cout);
    (void)film_gemm(out, cond_dim, 0, d, b.mish_cond, r->cond_w, b.film + r->film_offset,
                    b.scratch[0]);
  }

  float* const* w = b.work.data();
  const float* cur = x;
  for (int i = 0; i < levels_; ++i) {
    run_res(down_res_[2 * i], cur, w[0], w[1], w[2], b, ex);
    run_res(down_res_[2 * i + 1], w[0], b.skips[i], w[1], w[2], b, ex);
    if (i < levels_ - 1) {
      run_conv(downsample_[i], b.skips[i], w[3], b, ex);
      cur = w[3];
    } else {
      cur = b.skips[i];
    }
  }
  run_res(mid_[0], cur, w[0], w[1], w[2], b, ex);
  run_res(mid_[1], w[0], w[3], w[1], w[2], b, ex);
  cur = w[3];
  for (int u = 0; u < levels_ - 1; ++u) {
    const int i = levels_ - 1 - u;
    const ResBlock& r0 = up_res_[2 * u];
    const std::size_t half =
        static_cast<std::size_t>(r0.cin / 2) * static_cast<std::size_t>(r0.length);
    std::memcpy(w[4], cur, half * sizeof(float));
    std::memcpy(w[4] + half, b.skips[i], half * sizeof(float));
    run_res(r0, w[4], w[0], w[1], w[2], b, ex);
    run_res(up_res_[2 * u + 1], w[0], w[3], w[1], w[2], b, ex);
    const Up& up = upsample_[u];
    k::conv_transpose1d(up.shape, w[3], up.w, up.b, w[2], b.scratch[0]);
    cur = w[2];
  }
  run_conv_block(final_block_, cur, w[0], b, ex);
  run_conv(final_conv_, w[0], eps, b, ex);
}

double ConditionalUnet1D::flops() const {
  double macs = 0;
  const double d = config_.unet.step_embed_dim;
  macs += d * 4 * d * 2;
  auto conv = [&](const k::Conv1dShape& s) { macs += conv_macs(s); };
  for (const ResBlock* r : all_res_) {
    conv(r->b0.conv.shape);
    conv(r->b1.conv.shape);
    if (r->has_residual) conv(r->residual.shape);
    macs += static_cast<double>(config_.cond_dim()) *
            (config_.unet.cond_predict_scale ? 2 * r->cout : r->cout);
  }
  for (const Conv& c : downsample_) conv(c.shape);
  for (const Up& u : upsample_) {
    macs += static_cast<double>(u.shape.in_channels) * u.shape.out_channels * u.shape.kernel *
            u.shape.length;
  }
  conv(final_block_.conv.shape);
  conv(final_conv_.shape);
  return 2 * macs;
}

}  // namespace gendp
