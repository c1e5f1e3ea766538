// Sequence sampling, learning-rate schedule and EMA of the training loop.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <numbers>
#include <set>

#include "core/init_error.h"
#include "train/ema.h"
#include "train/lr_schedule.h"
#include "train/sequence_sampler.h"

namespace gendp::train {
namespace {

// Brute force: every start offset s in [-pad_before, len - horizon + pad_after]; slot j
// shows frame clamp(s + j, 0, len - 1).
TEST(SequenceSampler, WindowsMatchClampedFrameIndices) {
  const std::vector<std::int64_t> lengths = {5, 20, 1, 16};
  const std::vector<bool> use = {true, true, true, false};
  const int horizon = 16, pad_before = 1, pad_after = 7;
  const auto windows = make_sample_windows(lengths, use, horizon, pad_before, pad_after);
  std::size_t expected_count = 0;
  std::size_t w = 0;
  for (std::size_t e = 0; e < lengths.size(); ++e) {
    if (!use[e]) continue;
    const std::int64_t len = lengths[e];
    for (std::int64_t s = -pad_before; s <= len - horizon + pad_after; ++s, ++w) {
      ++expected_count;
      ASSERT_LT(w, windows.size());
      EXPECT_EQ(windows[w].episode, static_cast<int>(e));
      for (int j = 0; j < horizon; ++j) {
        const std::int64_t expect = std::clamp<std::int64_t>(s + j, 0, len - 1);
        ASSERT_EQ(windows[w].frame_of_slot(j), expect) << "episode " << e << " start " << s;
      }
    }
  }
  EXPECT_EQ(windows.size(), expected_count);
  // Episode 0 (5 frames, horizon 16): -1 ..(5-16+7) = -4 -> no windows at all.
  for (const auto& win : windows) EXPECT_NE(win.episode, 0);
  // Episode 3 is masked out.
  for (const auto& win : windows) EXPECT_NE(win.episode, 3);
}

TEST(SequenceSampler, RejectsEmptyEpisodeAndBadHorizon) {
  EXPECT_THROW(make_sample_windows({0}, {true}, 16, 1, 7), std::invalid_argument);
  EXPECT_THROW(make_sample_windows({10}, {true}, 0, 0, 0), std::invalid_argument);
  EXPECT_NO_THROW(make_sample_windows({0}, {false}, 16, 1, 7));
}

TEST(SequenceSampler, ValidationMaskIsSeededAndProper) {
  const auto a = validation_mask(20, 0.1, 42), b = validation_mask(20, 0.1, 42);
  EXPECT_EQ(a, b);
  EXPECT_EQ(std::count(a.begin(), a.end(), true), 2);
  const auto c = validation_mask(20, 0.1, 43);
  EXPECT_NE(a, c);  // different seeds pick different episodes (checked for these seeds)
  const auto one = validation_mask(3, 0.01, 1);
  EXPECT_EQ(std::count(one.begin(), one.end(), true), 1);  // at least one
  const auto most = validation_mask(3, 0.99, 1);
  EXPECT_EQ(std::count(most.begin(), most.end(), true), 2);  // never all
  const auto single = validation_mask(1, 0.5, 1);
  EXPECT_EQ(std::count(single.begin(), single.end(), true), 0);
}

// Windows whose current frame (slot 1: n_obs_steps 2) is before frame 4 weigh 3, the others
// 1: drawn with evenly spread words, the start windows come up 3x as often per window, and
// every window is reachable.
TEST(SequenceSampler, StartWeightedDrawsFavourEpisodeStarts) {
  const auto windows = make_sample_windows({20, 12}, {true, true}, 16, 1, 7);
  const auto cdf = start_weighted_cdf(windows, 1, 4, 3.0);
  ASSERT_EQ(cdf.size(), windows.size());
  std::vector<int> counts(windows.size(), 0);
  const int draws = 1 << 20;
  for (int i = 0; i < draws; ++i) {
    const auto k = pick_window(cdf, static_cast<std::uint32_t>(i) * 4096u);
    ASSERT_GE(k, 0);
    ASSERT_LT(k, static_cast<std::int64_t>(windows.size()));
    ++counts[static_cast<std::size_t>(k)];
  }
  int starts = 0;
  for (std::size_t i = 0; i < windows.size(); ++i) {
    const bool start = windows[i].frame_of_slot(1) < 4;
    starts += start;
    const double expect = draws * (start ? 3.0 : 1.0) / cdf.back();
    EXPECT_NEAR(counts[i], expect, 0.01 * expect) << "window " << i;
  }
  EXPECT_EQ(starts, 8);  // frames 0-3 of both episodes
  EXPECT_DOUBLE_EQ(cdf.back(), windows.size() + 2.0 * starts);
  // Weight 1 is uniform; the extreme words stay inside the range.
  const auto flat = start_weighted_cdf(windows, 1, 4, 1.0);
  EXPECT_DOUBLE_EQ(flat.back(), static_cast<double>(windows.size()));
  EXPECT_EQ(pick_window(flat, 0u), 0);
  EXPECT_EQ(pick_window(flat, 0xFFFFFFFFu), static_cast<std::int64_t>(windows.size()) - 1);
}

TEST(LrSchedule, WarmupThenHalfCosine) {
  EXPECT_DOUBLE_EQ(cosine_warmup_factor(0, 500, 10500), 0.0);
  EXPECT_DOUBLE_EQ(cosine_warmup_factor(250, 500, 10500), 0.5);
  EXPECT_DOUBLE_EQ(cosine_warmup_factor(500, 500, 10500), 1.0);
  EXPECT_NEAR(cosine_warmup_factor(5500, 500, 10500), 0.5, 1e-12);
  EXPECT_NEAR(cosine_warmup_factor(3000, 500, 10500), 0.5 * (1 + std::cos(std::numbers::pi * 0.25)),
              1e-12);
  EXPECT_NEAR(cosine_warmup_factor(10500, 500, 10500), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(cosine_warmup_factor(20000, 500, 10500), 0.0);  // clamped, never negative
  EXPECT_DOUBLE_EQ(cosine_warmup_factor(0, 0, 100), 1.0);
}

TEST(Ema, DecayWarmsUpLikeDiffusionPolicy) {
  EmaConfig c;  // power 0.75, max 0.9999
  EXPECT_EQ(ema_decay(c, 0), 0.0);
  EXPECT_EQ(ema_decay(c, 1), 0.0);
  EXPECT_NEAR(ema_decay(c, 2), 1 - std::pow(2.0, -0.75), 1e-15);
  EXPECT_NEAR(ema_decay(c, 101), 1 - std::pow(101.0, -0.75), 1e-15);
  EXPECT_EQ(ema_decay(c, 100000000), 0.9999);
}

TEST(Ema, AveragesParametersAndCopiesBack) {
  torch::manual_seed(0);
  torch::nn::Linear lin(3, 2);
  EmaConfig c;
  ParameterEma ema(*lin, c);
  const torch::Tensor w0 = lin->weight.detach().clone();
  // Update 0 and 1 have decay 0: the EMA equals the current weights.
  {
    torch::NoGradGuard g;
    lin->weight.add_(1.0);
  }
  ema.update(*lin);
  ema.update(*lin);
  EXPECT_TRUE(torch::equal(ema.values()[0].second, lin->weight));
  // Update 2: decay d = 1 - 2^-0.75: ema = d * ema + (1 - d) * w.
  const torch::Tensor before = ema.values()[0].second.clone();
  {
    torch::NoGradGuard g;
    lin->weight.mul_(3.0);
  }
  ema.update(*lin);
  const double d = 1 - std::pow(2.0, -0.75);
  EXPECT_NEAR(ema.last_decay(), d, 1e-15);
  EXPECT_TRUE(
      torch::allclose(ema.values()[0].second, before * d + lin->weight * (1 - d), 1e-6, 1e-7));
  torch::nn::Linear other(3, 2);
  ema.copy_to(*other);
  EXPECT_TRUE(torch::equal(other->weight, ema.values()[0].second));
  EXPECT_FALSE(torch::equal(other->weight, w0));
}

}  // namespace
}  // namespace gendp::train

#include "train/train_config_yaml.h"

namespace gendp::train {
namespace {

TEST(TrainConfigYaml, ReadsEveryKeyAndNamesBadOnes) {
  const auto c = parse_train_config(
      YAML::Load("train: {steps: 100, batch_size: 8, lr: 3.0e-4, betas: [0.9, 0.99], seed: 7, "
                 "threads: 1, val_ratio: 0.2, symmetric_gripper: true, augment_shift_m: 0.02, "
                 "augment_yaw_deg: 5, encoder_dropout: 0, start_frames: 24, start_weight: 4}"),
      "t.yaml");
  EXPECT_EQ(c.steps, 100);
  EXPECT_TRUE(c.symmetric_gripper);
  EXPECT_DOUBLE_EQ(c.augment_shift_m, 0.02);
  EXPECT_DOUBLE_EQ(c.augment_yaw_deg, 5);
  EXPECT_DOUBLE_EQ(c.encoder_dropout, 0);
  EXPECT_EQ(c.start_frames, 24);
  EXPECT_DOUBLE_EQ(c.start_weight, 4);
  EXPECT_TRUE(c.weights_starts());
  EXPECT_FALSE(TrainConfig{}.weights_starts());          // uniform unless asked
  EXPECT_DOUBLE_EQ(TrainConfig{}.encoder_dropout, 0.4);  // spec §4
  EXPECT_EQ(c.batch_size, 8);
  EXPECT_DOUBLE_EQ(c.lr, 3e-4);
  EXPECT_DOUBLE_EQ(c.beta1, 0.9);
  EXPECT_DOUBLE_EQ(c.beta2, 0.99);
  EXPECT_EQ(c.seed, 7u);
  EXPECT_EQ(parse_train_config(YAML::Load("other: 1"), "t.yaml").steps, TrainConfig{}.steps);
  auto error_of = [](const char* text) -> std::string {
    try {
      parse_train_config(YAML::Load(text), "t.yaml");
    } catch (const InitError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("train: {stepz: 1}").find("train.stepz: unknown key"), std::string::npos);
  EXPECT_NE(error_of("train: {lr: fast}").find("train.lr: expected a number"), std::string::npos);
  EXPECT_NE(error_of("train: {batch_size: 0}").find("batch_size"), std::string::npos);
  EXPECT_NE(error_of("train: {betas: [0.9]}").find("train.betas"), std::string::npos);
  EXPECT_NE(error_of("train: {augment_yaw_deg: -1}").find("augment_yaw_deg"), std::string::npos);
  EXPECT_NE(error_of("train: {encoder_dropout: 1}").find("encoder_dropout"), std::string::npos);
  EXPECT_NE(error_of("train: {start_weight: 0.5}").find("start_weight"), std::string::npos);
  EXPECT_NE(error_of("train: {start_frames: -1}").find("start_frames"), std::string::npos);
}

}  // namespace
}  // namespace gendp::train
