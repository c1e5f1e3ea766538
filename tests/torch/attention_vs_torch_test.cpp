// kernels::attention (and attention_ref) against the DINOv2 / timm Attention forward written
// out in libtorch ops (CPU, one thread) on the same random weights:
//
//   qkv = linear(x, Wqkv, bqkv).reshape(T, 3, H, d).permute(1, 2, 0, 3)
//   q, k, v = qkv[0] * d^-0.5, qkv[1], qkv[2]
//   y = linear(softmax(q @ k^T, -1) @ v).transpose(0, 1).reshape(T, D), Wproj, bproj)
//
// Tolerance: max |ours - torch| <= 1e-4 · max |torch| over the whole output (both sides are
// float; the in-tree bound test, tests/attention_test.cpp, checks the per-element summation
// bound between our two paths; torch's oneDNN/OpenBLAS summation order is unknown).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "kernels/attention.h"
#include "train/torch_view.h"

namespace gendp {
namespace {

namespace F = torch::nn::functional;
namespace k = kernels;
using train::copy_to_buffer;
using train::tensor_view;

class AttentionVsTorch : public ::testing::Test {
 protected:
  void SetUp() override {
    torch::set_num_threads(1);
    torch::manual_seed(4321);
  }
  static std::vector<float> random(std::size_t n, float scale = 1.0f) {
    std::vector<float> v(n);
    copy_to_buffer((torch::rand({static_cast<std::int64_t>(n)}) * 2.0f - 1.0f) * scale, v);
    return v;
  }
  static std::int64_t i64(std::size_t v) { return static_cast<std::int64_t>(v); }
};

torch::Tensor torch_attention(const k::AttentionShape& s, const torch::Tensor& x,
                              const torch::Tensor& w_qkv, const torch::Tensor& b_qkv,
                              const torch::Tensor& w_proj, const torch::Tensor& b_proj) {
  const auto T = static_cast<std::int64_t>(s.tokens), D = static_cast<std::int64_t>(s.dim),
             H = static_cast<std::int64_t>(s.heads), d = D / H;
  const auto qkv = F::linear(x, w_qkv, b_qkv).reshape({T, 3, H, d}).permute({1, 2, 0, 3});
  const auto q = qkv[0] * k::attention_scale(s.dim / s.heads);
  const auto attn = torch::softmax(torch::matmul(q, qkv[1].transpose(-2, -1)), -1);
  const auto o = torch::matmul(attn, qkv[2]).transpose(0, 1).reshape({T, D});
  return F::linear(o, w_proj, b_proj);
}

void expect_close_to(const std::vector<float>& ours, const std::vector<float>& theirs,
                     const std::string& what) {
  double max_abs = 0.0, worst = 0.0;
  for (float v : theirs) max_abs = std::max(max_abs, std::fabs(double(v)));
  for (std::size_t i = 0; i < ours.size(); ++i) {
    worst = std::max(worst, std::fabs(double(ours[i]) - theirs[i]));
  }
  EXPECT_LE(worst, 1e-4 * max_abs) << what;
  std::printf("[ max |err| ] %-28s %.3g (max |y| %.3g, ratio %.3g)\n", what.c_str(), worst, max_abs,
              worst / max_abs);
}

TEST_F(AttentionVsTorch, MatchesTorchOps) {
  const k::AttentionShape cases[] = {{197, 384, 6}, {5, 64, 4}, {37, 64, 1}, {1, 64, 4}};
  for (const k::AttentionShape& s : cases) {
    const std::size_t T = s.tokens, D = s.dim;
    // Token and weight scales as in the unit test: O(1) q, k, v and attention scores.
    const float g = 3.0f / std::sqrt(static_cast<float>(D));
    const auto x = random(T * D), w_qkv = random(3 * D * D, g), b_qkv = random(3 * D),
               w_proj = random(D * D, g), b_proj = random(D);
    std::vector<float> y(T * D), y_ref(T * D), theirs(T * D);
    std::vector<float> scratch(k::attention_scratch_floats(s)),
        ref_scratch(k::attention_ref_scratch_floats(s));
    ASSERT_TRUE(k::attention(s, x.data(), w_qkv.data(), b_qkv.data(), w_proj.data(), b_proj.data(),
                             y.data(), scratch));
    ASSERT_TRUE(k::attention_ref(s, x.data(), w_qkv.data(), b_qkv.data(), w_proj.data(),
                                 b_proj.data(), y_ref.data(), ref_scratch));
    copy_to_buffer(torch_attention(s, tensor_view(x.data(), {i64(T), i64(D)}),
                                   tensor_view(w_qkv.data(), {i64(3 * D), i64(D)}),
                                   tensor_view(b_qkv.data(), {i64(3 * D)}),
                                   tensor_view(w_proj.data(), {i64(D), i64(D)}),
                                   tensor_view(b_proj.data(), {i64(D)})),
                   theirs);
    const std::string name = "attention_T" + std::to_string(T) + "_D" + std::to_string(D) + "_H" +
                             std::to_string(s.heads);
    expect_close_to(y, theirs, name);
    expect_close_to(y_ref, theirs, name + "_ref");
  }
}

}  // namespace
}  // namespace gendp
