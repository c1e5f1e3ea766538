// The optimised neural-op kernels against libtorch (CPU, one thread) on the same random data.
//
// Tolerances:
//   * conv1d / stride-2 conv / conv-transpose / linear: both sides sum n = (taps + 1) float
//     terms in unknown orders (oneDNN/OpenBLAS on the torch side), so each output is within
//     2·γ_n·(|W|*|x| + |b|) of the other, γ_n = n·2^-24 (the standard summation bound); the
//     bound is evaluated per output with torch on |W|, |x|, |b|.
//   * GroupNorm / LayerNorm: 2e-6 absolute on O(1) outputs (float two-pass moments on both
//     sides; observed ~3e-7).
//   * Mish / GELU: 1e-6 + 1e-6·|y| (each side ~1-4 ulp from the exact value).
//   * softmax: 2e-6·y + 1e-9 (exp ~1 ulp, the row sum and the division/reciprocal).
//   * sinusoidal embedding: |t|·2^-22 + 2e-6 (a 1-ulp difference in exp moves t·freq by
//     ulp(t)).
//   * max over groups: exact.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "kernels/activations.h"
#include "kernels/conv1d.h"
#include "kernels/conv_transpose1d.h"
#include "kernels/group_max.h"
#include "kernels/linear.h"
#include "kernels/norm.h"
#include "kernels/sinusoidal_embedding.h"
#include "train/torch_view.h"

namespace gendp {
namespace {

namespace F = torch::nn::functional;
namespace k = kernels;
using train::copy_to_buffer;
using train::tensor_view;

class KernelsVsTorch : public ::testing::Test {
 protected:
  void SetUp() override {
    torch::set_num_threads(1);
    torch::manual_seed(1234);
  }
  // Uniform in [lo, hi), drawn with torch's RNG and copied out through copy_to_buffer.
  static std::vector<float> random(std::size_t n, float lo = -1.0f, float hi = 1.0f) {
    std::vector<float> v(n);
    copy_to_buffer(torch::rand({static_cast<std::int64_t>(n)}) * (hi - lo) + lo, v);
    return v;
  }
  static std::int64_t i64(std::size_t v) { return static_cast<std::int64_t>(v); }
};

// Checks |ours - theirs| <= 2·γ_n·bound element-wise and reports the worst error.
void expect_within_sum_bound(const std::vector<float>& ours, const torch::Tensor& theirs,
                             const torch::Tensor& abs_bound, std::size_t terms,
                             const std::string& what) {
  std::vector<float> t(ours.size()), b(ours.size());
  copy_to_buffer(theirs, t);
  copy_to_buffer(abs_bound, b);
  const double gamma = 2.0 * static_cast<double>(terms + 2) * std::ldexp(1.0, -24);
  double worst = 0.0;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    worst = std::max(worst, std::fabs(double(ours[i]) - t[i]));
    ASSERT_NEAR(ours[i], t[i], gamma * b[i] + 1e-30) << what << " at " << i;
  }
  std::printf("[ max |err| ] %-24s %.3g\n", what.c_str(), worst);
}

void expect_close(const std::vector<float>& ours, const torch::Tensor& theirs, double abs_tol,
                  double rel_tol, const std::string& what) {
  std::vector<float> t(ours.size());
  copy_to_buffer(theirs, t);
  double worst = 0.0;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    worst = std::max(worst, std::fabs(double(ours[i]) - t[i]));
    ASSERT_NEAR(ours[i], t[i], abs_tol + rel_tol * std::fabs(t[i])) << what << " at " << i;
  }
  std::printf("[ max |err| ] %-24s %.3g\n", what.c_str(), worst);
}

TEST_F(KernelsVsTorch, TensorViewSharesMemoryAndCopiesBack) {
  std::vector<float> buf = {1, 2, 3, 4, 5, 6};
  auto t = tensor_view(buf.data(), {2, 3});
  EXPECT_EQ(t.data_ptr<float>(), buf.data());
  t.mul_(2.0f);
  EXPECT_EQ(buf[5], 12.0f);
  std::vector<float> out(6);
  copy_to_buffer(t.transpose(0, 1).to(torch::kFloat64), out);  // strided, double
  const std::vector<float> expected = {2, 8, 4, 10, 6, 12};
  EXPECT_EQ(out, expected);
  EXPECT_THROW(copy_to_buffer(t, std::span<float>(out.data(), 5)), std::invalid_argument);
  const std::vector<float> cbuf = {7, 8};
  EXPECT_EQ(tensor_view(cbuf.data(), {2}).sum().item<float>(), 15.0f);
}

TEST_F(KernelsVsTorch, Conv1dSameStride2And1x1) {
  struct Case {
    k::Conv1dShape s;
    const char* name;
  };
  const Case cases[] = {
      {k::conv1d_same_shape(256, 256, 16, 5), "same_C256_L16_K5"},
      {k::conv1d_same_shape(512, 512, 8, 5), "same_C512_L8_K5"},
      {k::conv1d_same_shape(33, 17, 100, 3), "same_C33to17_L100_K3"},
      {k::conv1d_same_shape(7, 1, 1, 5), "same_C7to1_L1_K5"},
      {k::conv1d_downsample_shape(256, 16), "down_C256_L16"},
      {k::conv1d_downsample_shape(17, 33), "down_C17_L33"},
      {k::conv1x1_shape(256, 512, 16), "1x1_C256to512_L16"},
      {k::conv1x1_shape(17, 7, 100), "1x1_C17to7_L100"},
  };
  for (const Case& c : cases) {
    const k::Conv1dShape& s = c.s;
    const std::size_t lout = k::conv1d_out_length(s);
    const auto x = random(s.in_channels * s.length);
    const auto w = random(s.out_channels * s.in_channels * s.kernel);
    const auto b = random(s.out_channels);
    std::vector<float> y(s.out_channels * lout), scratch(k::conv1d_scratch_floats(s));
    ASSERT_TRUE(k::conv1d(s, x.data(), w.data(), b.data(), y.data(), scratch));

    const auto tx = tensor_view(x.data(), {1, i64(s.in_channels), i64(s.length)});
    const auto tw = tensor_view(w.data(), {i64(s.out_channels), i64(s.in_channels), i64(s.kernel)});
    const auto tb = tensor_view(b.data(), {i64(s.out_channels)});
    const auto opts = [&](const torch::Tensor& bias) {
      return F::Conv1dFuncOptions().bias(bias).stride(i64(s.stride)).padding(i64(s.padding));
    };
    const auto ref = F::conv1d(tx, tw, opts(tb));
    ASSERT_EQ(ref.size(2), i64(lout)) << c.name;
    const auto bound = F::conv1d(tx.abs(), tw.abs(), opts(tb.abs()));
    expect_within_sum_bound(y, ref, bound, s.in_channels * s.kernel, c.name);
  }
}

TEST_F(KernelsVsTorch, ConvTranspose1dUpsample) {
  for (auto [cin, cout, l] :
       {std::tuple{256u, 256u, 8u}, {512u, 512u, 4u}, {17u, 33u, 7u}, {3u, 5u, 1u}}) {
    const auto s = k::ConvTranspose1dShape{cin, cout, l, 4, 2, 1};
    const std::size_t lout = k::conv_transpose1d_out_length(s);
    const auto x = random(cin * l), w = random(cin * cout * 4), b = random(cout);
    std::vector<float> y(cout * lout), scratch(k::conv_transpose1d_scratch_floats(s));
    ASSERT_TRUE(k::conv_transpose1d(s, x.data(), w.data(), b.data(), y.data(), scratch));
    const auto tx = tensor_view(x.data(), {1, i64(cin), i64(l)});
    const auto tw = tensor_view(w.data(), {i64(cin), i64(cout), 4});
    const auto tb = tensor_view(b.data(), {i64(cout)});
    const auto opts = [](const torch::Tensor& bias) {
      return F::ConvTranspose1dFuncOptions().bias(bias).stride(2).padding(1);
    };
    const auto ref = F::conv_transpose1d(tx, tw, opts(tb));
    ASSERT_EQ(ref.size(2), i64(2 * l));
    const auto bound = F::conv_transpose1d(tx.abs(), tw.abs(), opts(tb.abs()));
    expect_within_sum_bound(y, ref, bound, cin * 4,
                            "convT_C" + std::to_string(cin) + "_L" + std::to_string(l));
  }
}

TEST_F(KernelsVsTorch, Linear) {
  for (auto [rows, in, out] :
       {std::tuple{1u, 256u, 1024u}, {2u, 512u, 2048u}, {257u, 384u, 1152u}, {17u, 33u, 7u}}) {
    const auto x = random(rows * in), w = random(out * in), b = random(out);
    std::vector<float> y(rows * out), scratch(k::linear_scratch_floats(rows, in, out));
    ASSERT_TRUE(k::linear(rows, in, out, x.data(), w.data(), b.data(), y.data(), scratch));
    const auto tx = tensor_view(x.data(), {i64(rows), i64(in)});
    const auto tw = tensor_view(w.data(), {i64(out), i64(in)});
    const auto tb = tensor_view(b.data(), {i64(out)});
    expect_within_sum_bound(y, F::linear(tx, tw, tb), F::linear(tx.abs(), tw.abs(), tb.abs()), in,
                            "linear_" + std::to_string(rows) + "x" + std::to_string(in));
  }
}

TEST_F(KernelsVsTorch, GroupNormAndLayerNorm) {
  for (auto [groups, c, l] :
       {std::tuple{8u, 256u, 16u}, {8u, 512u, 8u}, {32u, 64u, 17u}, {1u, 7u, 33u}}) {
    const auto x = random(c * l, -2.0f, 3.0f), g = random(c, 0.5f, 1.5f), b = random(c);
    std::vector<float> y(c * l);
    ASSERT_TRUE(k::group_norm(groups, c, l, x.data(), g.data(), b.data(), y.data()));
    const auto ref = F::group_norm(tensor_view(x.data(), {1, i64(c), i64(l)}),
                                   F::GroupNormFuncOptions(i64(groups))
                                       .weight(tensor_view(g.data(), {i64(c)}))
                                       .bias(tensor_view(b.data(), {i64(c)}))
                                       .eps(1e-5));
    expect_close(y, ref, 2e-6, 0.0, "group_norm_G" + std::to_string(groups));
  }
  for (auto [rows, dim] : {std::pair{257u, 384u}, {16u, 256u}, {7u, 33u}}) {
    const auto x = random(rows * dim, -2.0f, 3.0f), g = random(dim, 0.5f, 1.5f), b = random(dim);
    std::vector<float> y(rows * dim);
    ASSERT_TRUE(k::layer_norm(rows, dim, x.data(), g.data(), b.data(), y.data(), 1e-6f));
    const auto ref = F::layer_norm(tensor_view(x.data(), {i64(rows), i64(dim)}),
                                   F::LayerNormFuncOptions({i64(dim)})
                                       .weight(tensor_view(g.data(), {i64(dim)}))
                                       .bias(tensor_view(b.data(), {i64(dim)}))
                                       .eps(1e-6));
    expect_close(y, ref, 2e-6, 0.0, "layer_norm_D" + std::to_string(dim));
  }
}

TEST_F(KernelsVsTorch, Activations) {
  const std::size_t n = 100003;  // not a batch multiple
  const auto x = random(n, -25.0f, 25.0f);
  const auto tx = tensor_view(x.data(), {i64(n)});
  std::vector<float> y(n);
  k::mish(x.data(), y.data(), n);
  expect_close(y, F::mish(tx), 1e-6, 1e-6, "mish");
  k::gelu(x.data(), y.data(), n);
  expect_close(y, F::gelu(tx), 1e-6, 1e-6, "gelu");
  k::relu(x.data(), y.data(), n);
  expect_close(y, torch::relu(tx), 0.0, 0.0, "relu");
  // Special values agree too (NaN and infinities follow the same formulas).
  const std::vector<float> special = {std::nanf(""), INFINITY, -INFINITY, 20.0f, -100.0f, 0.0f};
  const auto ts = tensor_view(special.data(), {6});
  std::vector<float> ys(6), ts_out(6);
  for (int op = 0; op < 2; ++op) {
    (op == 0 ? k::mish : k::gelu)(special.data(), ys.data(), 6);
    copy_to_buffer(op == 0 ? F::mish(ts) : F::gelu(ts), ts_out);
    for (int i = 0; i < 6; ++i) {
      if (std::isnan(ts_out[i])) {
        EXPECT_TRUE(std::isnan(ys[i])) << op << " " << special[i];
      } else if (std::isinf(ts_out[i])) {
        EXPECT_EQ(ys[i], ts_out[i]) << op << " " << special[i];
      } else {
        EXPECT_NEAR(ys[i], ts_out[i], 1e-6) << op << " " << special[i];
      }
    }
  }
}

TEST_F(KernelsVsTorch, SoftmaxRows) {
  for (auto [rows, cols] : {std::pair{6u * 257u, 257u}, {7u, 17u}, {3u, 1u}}) {
    const auto x = random(rows * cols, -8.0f, 8.0f);
    std::vector<float> y(rows * cols);
    k::softmax_rows(rows, cols, x.data(), y.data());
    const auto ref =
        F::softmax(tensor_view(x.data(), {i64(rows), i64(cols)}), F::SoftmaxFuncOptions(1));
    expect_close(y, ref, 1e-9, 2e-6, "softmax_" + std::to_string(cols));
  }
}

TEST_F(KernelsVsTorch, GroupMax) {
  const std::size_t c = 64, g = 128, s = 32;
  const auto x = random(c * g * s);
  std::vector<float> y(c * g);
  k::group_max(c, g, s, x.data(), y.data());
  expect_close(y, torch::amax(tensor_view(x.data(), {i64(c), i64(g), i64(s)}), {-1}), 0.0, 0.0,
               "group_max");
}

// Diffusion Policy's SinusoidalPosEmb.forward, written with torch ops.
torch::Tensor sinusoidal_pos_emb(const torch::Tensor& x, std::int64_t dim) {
  const std::int64_t half = dim / 2;
  const double scale = std::log(10000.0) / static_cast<double>(half - 1);
  auto emb = torch::exp(torch::arange(half) * -scale);
  emb = x.unsqueeze(1) * emb.unsqueeze(0);
  return torch::cat({emb.sin(), emb.cos()}, -1);
}

TEST_F(KernelsVsTorch, SinusoidalEmbedding) {
  std::vector<float> t;
  for (int i = 0; i < 100; ++i) t.push_back(static_cast<float>(i));
  t.push_back(999.0f);
  for (std::int64_t dim : {128, 256, 33}) {
    const std::size_t width = k::sinusoidal_embedding_width(static_cast<std::size_t>(dim));
    std::vector<float> y(t.size() * width), ref(t.size() * width);
    k::sinusoidal_embedding(t.data(), t.size(), static_cast<std::size_t>(dim), y.data());
    copy_to_buffer(sinusoidal_pos_emb(tensor_view(t.data(), {i64(t.size())}), dim), ref);
    for (std::size_t i = 0; i < y.size(); ++i) {
      const float tb = t[i / width];
      ASSERT_NEAR(y[i], ref[i], std::fabs(tb) * std::ldexp(1.0f, -22) + 2e-6f)
          << "dim=" << dim << " t=" << tb << " i=" << i % width;
    }
  }
}

}  // namespace
}  // namespace gendp
