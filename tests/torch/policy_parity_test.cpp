// The policy runtime (core/policy.h) against the libtorch model (train/policy_model.h) with
// the same random weights, exported through train/policy_export.h and loaded through
// core/policy_weights.h: encoder output, U-Net noise prediction at several timesteps, and
// full DDIM-16 and DDPM-100 samples with the same Philox noise. Limit: max abs error <= 1e-4
// (features, noise predictions, and actions in normalised units), for both presets. The
// paper preset keeps every layer size but reads 1024 points per frame (the encoder's cost
// is linear in the centroid count, which is unchanged; only FPS/ball-query inputs shrink).
// The torch sampler does the scheduler arithmetic in float64, so the sample checks are
// also the "independent double-precision DDIM/DDPM" check of the runtime's float plans.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/policy.h"
#include "kernels/philox.h"
#include "tests/support/policy_test_data.h"
#include "train/policy_export.h"
#include "train/policy_model.h"
#include "train/torch_view.h"

namespace gendp {
namespace {

using train::copy_to_buffer;
using train::tensor_view;

constexpr double kLimit = 1e-4;

double max_abs_diff(std::span<const float> ours, const torch::Tensor& theirs) {
  std::vector<float> t(ours.size());
  copy_to_buffer(theirs, t);
  double m = 0;
  for (std::size_t i = 0; i < t.size(); ++i) m = std::max(m, std::abs(double(ours[i]) - t[i]));
  return m;
}

struct ParityRig {
  PolicyConfig config;
  train::PolicyNet net{nullptr};
  std::unique_ptr<const PolicyModel> model;
  std::vector<std::vector<float>> frames;
  torch::Tensor fields;  // (1, n_obs, C, N)
  // Privileged twin state (config.privileged_dim() floats; none for a published policy).
  std::vector<float> privileged;
  torch::Tensor privileged_tensor;  // (1, privileged_dim); undefined without
};

// A PolicyNet with random weights (GroupNorm gains and all biases randomised too), exported
// and loaded by the runtime under `runtime_config` (same architecture, any sampler).
ParityRig make_setup(const PolicyConfig& config, const std::string& tag) {
  ParityRig s;
  s.config = config;
  torch::manual_seed(7);
  s.net = train::PolicyNet(config);
  s.net->eval();
  {
    torch::NoGradGuard g;
    for (auto& p : s.net->named_parameters()) {
      if (p.key().ends_with("block.1.weight"))
        p.value().uniform_(0.8, 1.2);
      else if (p.key().ends_with(".bias"))
        p.value().uniform_(-0.1, 0.1);
    }
  }
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("gendp_parity_" + tag + std::to_string(::getpid()) + ".safetensors"))
                               .string();
  train::export_policy(s.net, test::test_action_normalizer(config), path);
  s.model = PolicyModel::load(path, config);
  std::filesystem::remove(path);
  const auto C = config.encoder.in_channels, N = config.encoder.num_points;
  s.fields = torch::empty({1, config.n_obs_steps, C, N});
  for (int f = 0; f < config.n_obs_steps; ++f) {
    s.frames.push_back(test::random_field(config, 100 + f));
    s.fields[0][f].copy_(tensor_view(s.frames.back().data(), {C, N}));
  }
  if (config.privileged_dim() == 2) {
    s.privileged = {0.6f, -0.8f};  // cos, sin of a yaw
    s.privileged_tensor = tensor_view(s.privileged.data(), {1, 2}).clone();
  }
  return s;
}

std::vector<const float*> frame_ptrs(const ParityRig& s) {
  std::vector<const float*> p;
  for (const auto& f : s.frames) p.push_back(f.data());
  return p;
}

// Philox noise in the runtime's element order, as a (1, H, D) tensor.
torch::Tensor philox_tensor(const PolicyConfig& c, std::uint64_t seed, std::uint64_t stream) {
  std::vector<float> v(static_cast<std::size_t>(c.horizon * c.action_dim()));
  kernels::philox_normal(seed, stream, 0, v);
  return tensor_view(v.data(), {1, c.horizon, c.action_dim()}).clone();
}

void check_encoder_and_unet(ParityRig& s, const char* name) {
  torch::NoGradGuard g;
  SerialExecutor ex;
  PolicyData data(*s.model);
  data.encode(frame_ptrs(s), ex, s.privileged);
  const auto cond = s.net->encode(s.fields, s.privileged_tensor);
  const double enc_err = max_abs_diff(data.global_cond(), cond);
  std::printf("[%s] encoder: max |ours - torch| = %.3g (max |y| %.3g)\n", name, enc_err,
              cond.abs().max().item<double>());
  EXPECT_LE(enc_err, kLimit);

  const int H = s.config.horizon, D = s.config.action_dim();
  auto x = torch::randn({1, H, D});
  std::vector<float> x_cm(static_cast<std::size_t>(H * D)), eps(x_cm.size());
  copy_to_buffer(x[0].t(), x_cm);  // (D, H) channel-major for the runtime
  std::vector<float> cond_buf(static_cast<std::size_t>(s.config.global_cond_dim()));
  copy_to_buffer(cond, cond_buf);
  for (int t : {0, 1, 37, 99}) {
    data.predict_noise(x_cm.data(), static_cast<float>(t), cond_buf.data(), eps.data(), ex);
    const auto theirs = s.net->predict_noise(x, torch::full({1}, t, torch::kLong), cond);
    const double err = max_abs_diff(eps, theirs[0].t());
    std::printf("[%s] unet t=%d: max |ours - torch| = %.3g (max |eps| %.3g)\n", name, t, err,
                theirs.abs().max().item<double>());
    EXPECT_LE(err, kLimit) << "t = " << t;
  }
}

void check_sample(ParityRig& s, SamplerKind kind, int steps, const char* name) {
  torch::NoGradGuard g;
  PolicyConfig c = s.config;
  c.diffusion.sampler = kind;
  c.diffusion.num_inference_steps = steps;
  // Same weights under the sampling config (the file's metadata does not fix the sampler).
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("gendp_parity_sample" + std::to_string(::getpid()) + ".safetensors"))
                               .string();
  train::export_policy(s.net, test::test_action_normalizer(s.config), path);
  auto model = PolicyModel::load(path, c);
  std::filesystem::remove(path);
  PolicyData data(*model);
  SerialExecutor ex;
  const std::uint64_t seed = 2024;
  const auto frames = frame_ptrs(s);
  ASSERT_TRUE(policy_step(*model, data, frames, seed, ex, s.privileged).ok());

  train::PolicyNet net = s.net;
  // The torch sampler reads sampler and steps from the net's config: a net over the same
  // parameters with the sampling config.
  train::PolicyNet sampler(c);
  sampler->eval();
  {
    auto dst = sampler->named_parameters();
    for (const auto& p : net->named_parameters()) dst[p.key()].copy_(p.value());
  }
  std::vector<torch::Tensor> noise;
  for (int k = 0; k < steps; ++k) noise.push_back(philox_tensor(c, seed, 1 + k));
  const auto cond = sampler->encode(s.fields, s.privileged_tensor);
  const auto x0 = train::sample_actions(sampler, cond, philox_tensor(c, seed, 0), noise);
  const double err = max_abs_diff(data.normalized_chunk(), x0);
  std::printf("[%s] %s-%d sample: max |ours - torch| = %.3g (normalised units)\n", name,
              sampler_name(kind), steps, err);
  EXPECT_LE(err, kLimit);
}

TEST(PolicyParity, CpuPreset) {
  torch::set_num_threads(1);
  ParityRig s = make_setup(PolicyConfig::cpu(), "cpu");
  check_encoder_and_unet(s, "cpu");
  check_sample(s, SamplerKind::kDdim, 16, "cpu");
  check_sample(s, SamplerKind::kDdpm, 100, "cpu");
}

// The cpu preset with one encoder or condition option changed: encoder and U-Net agree, and
// where the option adds to the condition, so does a DDIM-16 sample.
struct EncoderVariant {
  const char* name;  // the test's name
  void (*apply)(PolicyConfig&);
  bool sample;  // also compare a full DDIM-16 sample
};

class PolicyParityVariant : public ::testing::TestWithParam<EncoderVariant> {};

TEST_P(PolicyParityVariant, MatchesTheTorchModel) {
  torch::set_num_threads(1);
  const EncoderVariant& v = GetParam();
  PolicyConfig c = PolicyConfig::cpu();
  v.apply(c);
  ParityRig s = make_setup(c, std::string("cpu_") + v.name);
  const std::string label = std::string("cpu/") + v.name;
  check_encoder_and_unet(s, label.c_str());
  if (v.sample) check_sample(s, SamplerKind::kDdim, 16, label.c_str());
}

void with_pose_points(PolicyConfig& c) {
  c.encoder.gripper_points = 100;
  c.encoder.pose_points = 8;
}

INSTANTIATE_TEST_SUITE_P(
    CpuPreset, PolicyParityVariant,
    ::testing::Values(
        EncoderVariant{
            "minus_one_padding",
            [](PolicyConfig& c) { c.encoder.padding = kernels::BallQueryPadding::kMinusOne; },
            false},
        // the published encoder reads metres
        EncoderVariant{"unscaled_xyz", [](PolicyConfig& c) { c.encoder.xyz_scale = 1; }, false},
        EncoderVariant{"pose_points", with_pose_points, true},
        // SA1's centres from the object points only, the gripper's pose as pose points
        EncoderVariant{"object_centres",
                       [](PolicyConfig& c) {
                         with_pose_points(c);
                         c.encoder.object_centres = true;
                       },
                       true},
        // part centroids after the pose points, with object centres, at the Hang Mug recipe's
        // floor (configs/hang_mug.yaml): the weighted means and masses agree
        EncoderVariant{"part_centroids",
                       [](PolicyConfig& c) {
                         with_pose_points(c);
                         c.encoder.object_centres = true;
                         c.encoder.part_centroids = true;
                         c.encoder.part_centroid_floor = 0.4f;
                       },
                       true},
        // the part direction after three channels' centroids (body -> handle in Hang Mug)
        EncoderVariant{"part_direction",
                       [](PolicyConfig& c) {
                         with_pose_points(c);
                         c.encoder.object_centres = true;
                         c.encoder.in_channels = 6;
                         c.encoder.part_centroids = true;
                         c.encoder.part_centroid_floor = 0.4f;
                         c.encoder.part_direction_from = 1;
                         c.encoder.part_direction_to = 0;
                       },
                       true},
        // the object's yaw after the features (a twin-only diagnostic): condition, noise and
        // sample agree
        EncoderVariant{"privileged_yaw",
                       [](PolicyConfig& c) { c.privileged = PrivilegedState::kObjectYaw; }, true}),
    [](const ::testing::TestParamInfo<EncoderVariant>& i) { return std::string(i.param.name); });

// Why the cpu preset scales xyz: at initialisation, an encoder reading metres barely tells a
// scene from the same scene moved by 5 cm (relative change of the global feature), while
// the scaled one does. Same weights (the scale has no parameters), same fields.
TEST(PolicyParity, XyzScaleMakesTheFeatureSeeGeometry) {
  torch::NoGradGuard g;
  torch::manual_seed(11);
  PolicyConfig scaled = PolicyConfig::cpu(), metres = scaled;
  metres.encoder.xyz_scale = 1;
  ASSERT_EQ(scaled.encoder.xyz_scale, 20.0f);
  train::PointNet2Encoder a(scaled.encoder), b(metres.encoder);
  a->eval();
  b->eval();
  {
    auto dst = b->named_parameters();
    for (const auto& p : a->named_parameters()) dst[p.key()].copy_(p.value());
  }
  const auto C = scaled.encoder.in_channels, N = scaled.encoder.num_points;
  auto field = tensor_view(test::random_field(scaled, 5).data(), {1, C, N}).clone();
  auto moved = field.clone();
  moved[0][0] += 0.05;  // x + 5 cm
  auto change = [&](train::PointNet2Encoder& e) {
    const auto f0 = e->forward(field), f1 = e->forward(moved);
    return ((f1 - f0).norm() / f0.norm()).item<double>();
  };
  const double rel_scaled = change(a), rel_metres = change(b);
  std::printf("relative feature change for a 5 cm shift: scale 20 %.4f, metres %.4f\n", rel_scaled,
              rel_metres);
  EXPECT_GT(rel_scaled, 5 * rel_metres);
}

PolicyConfig paper_with_fewer_points() {
  PolicyConfig c = PolicyConfig::paper();
  c.encoder.num_points = 1024;
  return c;
}

// DDPM-10 exercises the multi-step DDPM ratios (prev_t = t - 10) at the paper's sizes.
TEST(PolicyParity, PaperPreset) {
  torch::set_num_threads(2);
  ParityRig s = make_setup(paper_with_fewer_points(), "paper");
  check_encoder_and_unet(s, "paper");
  check_sample(s, SamplerKind::kDdim, 16, "paper");
  check_sample(s, SamplerKind::kDdpm, 10, "paper");
}

// The paper's full DDPM-100 chain: ~2.5 CPU-minutes (both sides), so not in every ctest run.
// Run with --gtest_also_run_disabled_tests (measured: 6.7e-7, see the policy report).
TEST(PolicyParity, DISABLED_PaperPresetDdpm100) {
  torch::set_num_threads(2);
  ParityRig s = make_setup(paper_with_fewer_points(), "paper100");
  check_sample(s, SamplerKind::kDdpm, 100, "paper");
}

TEST(PolicyParity, TrainingLossIsTheNoisePredictionMse) {
  torch::manual_seed(3);
  PolicyConfig c = PolicyConfig::cpu();
  c.encoder.num_points = 300;
  c.encoder.sa1.npoint = 64;
  c.encoder.sa2.npoint = 16;
  train::PolicyNet net(c);
  net->eval();
  auto fields = torch::rand({2, c.n_obs_steps, c.encoder.in_channels, c.encoder.num_points}) * 0.3;
  auto actions = torch::rand({2, c.horizon, c.action_dim()}) * 2 - 1;
  auto noise = torch::randn_like(actions);
  auto t = torch::tensor({0, 73}, torch::kLong);
  auto loss = train::noise_prediction_loss(net, fields, actions, noise, t);
  // Independently: alpha-bar_0 from the closed form, the net on the noised actions.
  const double ab0 = std::pow(std::cos((1.0 / 100 + 0.008) / 1.008 * M_PI / 2), 2) /
                     std::pow(std::cos(0.008 / 1.008 * M_PI / 2), 2);
  const auto ac = train::alphas_cumprod_tensor(100);
  EXPECT_NEAR(ac[0].item<double>(), ab0, 1e-12);
  auto a = ac.to(torch::kFloat).index_select(0, t).view({-1, 1, 1});
  auto noisy = a.sqrt() * actions + (1 - a).sqrt() * noise;
  auto pred = net->predict_noise(noisy, t, net->encode(fields));
  EXPECT_NEAR(loss.item<double>(), (pred - noise).pow(2).mean().item<double>(), 1e-6);
  loss.backward();
  EXPECT_GT(net->obs_encoder->sa1->mlp_convs->ptr(0)
                ->named_parameters()["weight"]
                .grad()
                .abs()
                .sum()
                .item<double>(),
            0.0);
}

}  // namespace
}  // namespace gendp
