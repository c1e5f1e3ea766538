// The C++ DINOv2 backbone (core/dinov2_backbone.h) and its resize kernels against the
// libtorch reference (train/dinov2_reference.h: Hugging Face Dinov2Model's forward in torch
// ops) on the same random weights, stored in the published safetensors layout.
// Tolerance: max |ours - torch| <= 1e-4 · max |torch| over the whole output.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/dinov2_backbone.h"
#include "kernels/bicubic_resize.h"
#include "kernels/image_resize.h"
#include "platform/thread_pool.h"
#include "train/dinov2_reference.h"
#include "train/torch_view.h"

namespace gendp {
namespace {

namespace F = torch::nn::functional;
namespace k = kernels;
using train::copy_to_buffer;

double max_rel_error(const std::vector<float>& ours, const std::vector<float>& theirs,
                     const std::string& what) {
  EXPECT_EQ(ours.size(), theirs.size()) << what;
  double max_abs = 0.0, worst = 0.0;
  for (float v : theirs) max_abs = std::max(max_abs, std::fabs(double(v)));
  for (std::size_t i = 0; i < ours.size() && i < theirs.size(); ++i) {
    const double e = std::fabs(double(ours[i]) - theirs[i]);
    worst = std::isnan(e) ? INFINITY : std::max(worst, e);
  }
  std::printf("[ max |err| ] %-40s %.3g (max |y| %.3g, ratio %.3g)\n", what.c_str(), worst, max_abs,
              worst / max_abs);
  return worst / max_abs;
}

std::vector<float> to_vector(const torch::Tensor& t) {
  std::vector<float> v(static_cast<std::size_t>(t.numel()));
  copy_to_buffer(t, v);
  return v;
}

Dinov2Arch tiny_arch(int registers, bool swiglu) {
  Dinov2Arch a;
  a.dim = 64;
  a.depth = 2;
  a.heads = 4;
  a.mlp_hidden = swiglu ? 168 : 256;
  a.swiglu = swiglu;
  a.registers = registers;
  return a;
}

class Dinov2Parity : public ::testing::Test {
 protected:
  void SetUp() override {
    torch::set_num_threads(1);
    torch::manual_seed(77);
  }

  // Runs ours (forward_pixels, or compute() on `image` when given) and the reference on
  // the same weights and input; returns the error ratio.
  static double run(const Dinov2Arch& arch, int gh, int gw, PosEmbedInterpolation interp,
                    Dtype stored, int threads, const std::string& what,
                    const torch::Tensor* image = nullptr) {
    const auto weights = train::random_dinov2_weights(arch, 1234);
    const auto bytes = train::serialize_dinov2_weights(weights, stored);
    const auto file = SafetensorsFile::parse("random.safetensors", bytes);
    Dinov2Config cfg;
    cfg.custom_arch = arch;
    cfg.pos_interpolation = interp;
    cfg.round_resized_to_u8 = false;
    cfg.threads = threads;
    ThreadPool pool(threads);
    const int H = image ? static_cast<int>(image->size(0)) : gh * 10;
    const int W = image ? static_cast<int>(image->size(1)) : gw * 10;
    Dinov2Backbone ours(cfg, {H, W, gh, gw, 0}, pool, file);
    const int IH = gh * arch.patch, IW = gw * arch.patch;
    torch::Tensor pixels;
    std::vector<float> out(static_cast<std::size_t>(gh) * gw * arch.dim);
    const FeatureGridSpan span{out.data(), gh, gw, arch.dim};
    if (image) {
      pixels = train::dinov2_reference_preprocess(*image, IH, IW, false);
      const auto rgb = image->contiguous();
      BackboneInput in;
      in.color = {rgb.data_ptr<std::uint8_t>(), H, W};
      EXPECT_TRUE(ours.compute(in, span).ok()) << what;
    } else {
      pixels = torch::randn({1, 3, IH, IW});
      // Ours reads (IH, IW, 3) channel fastest.
      const auto hwc = to_vector(pixels[0].permute({1, 2, 0}).contiguous());
      EXPECT_TRUE(ours.forward_pixels(hwc, span).ok()) << what;
    }
    const auto ref = train::dinov2_reference_forward(train::round_dinov2_weights(weights, stored),
                                                     arch, interp, pixels);
    return max_rel_error(out, to_vector(ref), what);
  }
};

TEST_F(Dinov2Parity, TinyNonSquareGrid) {
  EXPECT_LE(run(tiny_arch(0, false), 5, 7, PosEmbedInterpolation::kBicubic, Dtype::kF32, 1,
                "tiny 5x7 bicubic"),
            1e-4);
}

TEST_F(Dinov2Parity, TinyRegistersAntialiasedInterpolation) {
  EXPECT_LE(run(tiny_arch(4, false), 6, 9, PosEmbedInterpolation::kBicubicAntialias, Dtype::kF32, 1,
                "tiny-reg 6x9 bicubic antialias"),
            1e-4);
}

TEST_F(Dinov2Parity, TinyOffsetInterpolationUpsampledGrid) {
  EXPECT_LE(run(tiny_arch(0, false), 40, 45, PosEmbedInterpolation::kBicubicOffset, Dtype::kF32, 2,
                "tiny 40x45 bicubic (n+0.1)/37"),
            1e-4);
}

TEST_F(Dinov2Parity, TinySwiGluBf16Weights) {
  EXPECT_LE(run(tiny_arch(0, true), 4, 6, PosEmbedInterpolation::kBicubic, Dtype::kBF16, 2,
                "tiny swiglu bf16 4x6"),
            1e-4);
}

TEST_F(Dinov2Parity, TinyF16Weights) {
  EXPECT_LE(run(tiny_arch(4, false), 3, 4, PosEmbedInterpolation::kBicubicAntialias, Dtype::kF16, 1,
                "tiny-reg f16 3x4"),
            1e-4);
}

TEST_F(Dinov2Parity, VitS14At24x32FromImage) {
  // The full ViT-S/14 shape at GenDP's 240x320 view (24x32 patches, 336x448 input), through
  // compute() from a uint8 image, two threads.
  const auto image = torch::randint(0, 256, {240, 320, 3}, torch::kUInt8);
  EXPECT_LE(run(dinov2_arch(Dinov2Size::kSmall, false), 24, 32, PosEmbedInterpolation::kBicubic,
                Dtype::kF32, 2, "vits14 24x32 image", &image),
            1e-4);
}

TEST_F(Dinov2Parity, VitS14RegAt24x32) {
  EXPECT_LE(run(dinov2_arch(Dinov2Size::kSmall, true), 24, 32,
                PosEmbedInterpolation::kBicubicAntialias, Dtype::kF32, 1, "vits14-reg 24x32"),
            1e-4);
}

TEST_F(Dinov2Parity, PreprocessingMatchesTorchvisionSemantics) {
  const auto image = torch::randint(0, 256, {240, 320, 3}, torch::kUInt8);
  Dinov2Config cfg;
  cfg.custom_arch = tiny_arch(0, false);
  SerialExecutor serial;
  const auto weights = train::random_dinov2_weights(*cfg.custom_arch, 1);
  const auto bytes = train::serialize_dinov2_weights(weights);
  const auto file = SafetensorsFile::parse("random.safetensors", bytes);
  const auto rgb = image.contiguous();
  for (bool round : {false, true}) {
    cfg.round_resized_to_u8 = round;
    Dinov2Backbone b(cfg, {240, 320, 24, 32, 0}, serial, file);
    std::vector<float> px(b.pixel_floats());
    ASSERT_TRUE(b.preprocess({rgb.data_ptr<std::uint8_t>(), 240, 320}, px).ok());
    for (bool aa : {true, false}) {
      // Upsampling: bilinear with and without antialias are the same filter.
      const auto ref =
          train::dinov2_reference_preprocess(image, 336, 448, round, aa)[0].permute({1, 2, 0});
      const auto theirs = to_vector(ref.contiguous());
      if (!round) {
        // torch computes the source coordinates in float (~2^-24 · 240 px off), ours in
        // double: up to ~0.01 of a uint8 step.
        EXPECT_LE(max_rel_error(px, theirs, aa ? "preprocess float (aa)" : "preprocess float"),
                  5e-5);
      } else {
        // Rounding may flip at exact .5 ties that float summation puts either side.
        std::size_t differ = 0;
        double worst = 0.0;
        for (std::size_t i = 0; i < px.size(); ++i) {
          const double e = std::fabs(double(px[i]) - theirs[i]);
          if (e > 1e-5) ++differ;
          worst = std::max(worst, e);
        }
        EXPECT_LE(worst, 1.0 / 255.0 / 0.224 + 1e-4);  // at most one uint8 step
        EXPECT_LE(differ, px.size() / 1000) << "rounded preprocessing differs in " << differ;
      }
    }
  }
}

// The resize kernels on their own, both paths, against F.interpolate.
TEST_F(Dinov2Parity, BicubicResizeMatchesInterpolate) {
  struct Case {
    int C, ih, iw, oh, ow;
    bool offset;
  } cases[] = {{16, 37, 37, 24, 32, false},
               {8, 37, 37, 50, 41, false},
               {4, 37, 37, 24, 32, true},
               {3, 5, 9, 13, 2, false},
               {2, 37, 37, 37, 37, false}};
  for (const Case& c : cases) {
    const auto src = torch::randn({1, c.C, c.ih, c.iw});
    auto opts = F::InterpolateFuncOptions().mode(torch::kBicubic).align_corners(false);
    float sh = k::bicubic_scale(c.ih, c.oh), sw = k::bicubic_scale(c.iw, c.ow);
    if (c.offset) {
      const double fh = (c.oh + 0.1) / c.ih, fw = (c.ow + 0.1) / c.iw;
      opts.scale_factor(std::vector<double>{fh, fw}).recompute_scale_factor(false);
      sh = static_cast<float>(1.0 / fh);
      sw = static_cast<float>(1.0 / fw);
    } else {
      opts.size(std::vector<std::int64_t>{c.oh, c.ow});
    }
    const auto ref = F::interpolate(src, opts);
    ASSERT_EQ(ref.size(2), c.oh);
    ASSERT_EQ(ref.size(3), c.ow);
    const auto hwc = to_vector(src[0].permute({1, 2, 0}).contiguous());
    const auto theirs = to_vector(ref[0].permute({1, 2, 0}).contiguous());
    std::vector<float> a(theirs.size()), b(theirs.size());
    ASSERT_TRUE(k::bicubic_resize(c.C, c.ih, c.iw, hwc.data(), c.oh, c.ow, sh, sw, a.data()));
    ASSERT_TRUE(k::bicubic_resize_ref(c.C, c.ih, c.iw, hwc.data(), c.oh, c.ow, sh, sw, b.data()));
    const std::string name = "bicubic " + std::to_string(c.ih) + "x" + std::to_string(c.iw) + "->" +
                             std::to_string(c.oh) + "x" + std::to_string(c.ow) +
                             (c.offset ? " offset" : "");
    EXPECT_LE(max_rel_error(a, theirs, name), 1e-5);
    EXPECT_LE(max_rel_error(b, theirs, name + " ref"), 1e-5);
  }
}

TEST_F(Dinov2Parity, AntialiasedResampleMatchesInterpolate) {
  struct Case {
    k::ResampleFilter f;
    int C, ih, iw, oh, ow;
  } cases[] = {{k::ResampleFilter::kCubic, 16, 37, 37, 24, 32},
               {k::ResampleFilter::kCubic, 5, 37, 37, 60, 11},
               {k::ResampleFilter::kTriangle, 3, 240, 320, 336, 448},
               {k::ResampleFilter::kTriangle, 3, 240, 320, 97, 130},
               {k::ResampleFilter::kTriangle, 2, 7, 3, 7, 3}};
  for (const Case& c : cases) {
    const auto src = torch::rand({1, c.C, c.ih, c.iw}) * 255.0;
    auto opts = F::InterpolateFuncOptions()
                    .size(std::vector<std::int64_t>{c.oh, c.ow})
                    .align_corners(false)
                    .antialias(true);
    if (c.f == k::ResampleFilter::kCubic) {
      opts.mode(torch::kBicubic);
    } else {
      opts.mode(torch::kBilinear);
    }
    const auto ref = F::interpolate(src, opts);
    const auto hwc = to_vector(src[0].permute({1, 2, 0}).contiguous());
    const auto theirs = to_vector(ref[0].permute({1, 2, 0}).contiguous());
    std::vector<float> a(theirs.size()), b(theirs.size());
    const std::size_t ty = k::resample_max_taps(c.ih, c.oh, c.f),
                      tx = k::resample_max_taps(c.iw, c.ow, c.f);
    std::vector<std::int32_t> ys(c.oh), yc(c.oh), xs(c.ow), xc(c.ow);
    std::vector<float> yw(c.oh * ty), xw(c.ow * tx),
        tmp(k::resample_aa_tmp_floats(c.ih, c.ow, c.C));
    ASSERT_TRUE(k::resample_axis_plan(c.ih, c.oh, c.f, ty, ys.data(), yc.data(), yw.data()));
    ASSERT_TRUE(k::resample_axis_plan(c.iw, c.ow, c.f, tx, xs.data(), xc.data(), xw.data()));
    const k::ResampleAxis ay{std::size_t(c.ih), std::size_t(c.oh), ty,
                             ys.data(),         yc.data(),         yw.data()};
    const k::ResampleAxis ax{std::size_t(c.iw), std::size_t(c.ow), tx,
                             xs.data(),         xc.data(),         xw.data()};
    ASSERT_TRUE(k::resample_aa(ay, ax, c.C, hwc.data(), tmp.data(), a.data()));
    ASSERT_TRUE(k::resample_aa_ref(c.f, c.C, c.ih, c.iw, hwc.data(), c.oh, c.ow, b.data()));
    const std::string name =
        std::string(c.f == k::ResampleFilter::kCubic ? "aa cubic " : "aa tri ") +
        std::to_string(c.ih) + "x" + std::to_string(c.iw) + "->" + std::to_string(c.oh) + "x" +
        std::to_string(c.ow);
    // torch's float source coordinates (see the preprocessing test) bound the agreement.
    EXPECT_LE(max_rel_error(a, theirs, name), 5e-5);
    EXPECT_LE(max_rel_error(b, theirs, name + " ref"), 5e-5);
  }
}

}  // namespace
}  // namespace gendp
