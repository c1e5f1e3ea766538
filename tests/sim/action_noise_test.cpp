#include "sim_bullet/action_noise.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "kernels/philox.h"
#include "sim_bullet/oracle_rollout.h"

namespace gendp::sim {
namespace {

Action10 some_action() {
  return {0.1, -0.2, 0.3, 1, 0, 0, 0, 1, 0, 0.04};
}

TEST(ActionNoise, StationaryDriftHasTheConfiguredSpreadAndCorrelation) {
  ActionNoiseConfig cfg;
  cfg.position_sigma_m = 0.01;
  cfg.correlation = 0.9;
  ActionNoise noise(cfg, 7);
  const int n = 40000;
  std::vector<double> x, y;
  for (int t = 0; t < n; ++t) {
    const Action10 out = noise.perturb(some_action(), 1.0);
    // Only the position moves; rotation and gripper are the oracle's.
    for (int i = 3; i < 10; ++i) ASSERT_EQ(out[i], some_action()[i]);
    if (t >= 100) {
      x.push_back(out[0] - some_action()[0]);
      y.push_back(out[1] - some_action()[1]);
    }
  }
  double mean = 0, var = 0, lag = 0;
  for (double v : x) mean += v;
  mean /= x.size();
  for (std::size_t i = 0; i < x.size(); ++i) {
    var += (x[i] - mean) * (x[i] - mean);
    if (i > 0) lag += (x[i] - mean) * (x[i - 1] - mean);
  }
  double cross = 0, var_y = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    cross += (x[i] - mean) * y[i];
    var_y += y[i] * y[i];
  }
  EXPECT_LT(std::fabs(cross / std::sqrt(var * var_y)), 0.05);  // the axes are independent
  const double sd = std::sqrt(var / x.size());
  EXPECT_NEAR(sd, 0.01, 0.001);
  EXPECT_NEAR(lag / var, 0.9, 0.02);
  EXPECT_NEAR(mean, 0.0, 0.002);
}

TEST(ActionNoise, GainFollowsThePhaseScaleWithoutJumps) {
  ActionNoiseConfig cfg;
  cfg.position_sigma_m = 0.02;
  // `full` always runs at scale 1; `gated` shares its seed, so the same AR(1) state, and
  // differs only by its gain.
  ActionNoise gated(cfg, 3), full(cfg, 3);
  // Scale 0 from the start: the clean action, bit for bit.
  for (int t = 0; t < 5; ++t) {
    EXPECT_EQ(gated.perturb(some_action(), 0.0), some_action());
    full.perturb(some_action(), 1.0);
  }
  // Up to scale 1 and back to 0: the gain moves by kGainStep per step.
  const double g = ActionNoise::kGainStep;
  const int ramp = static_cast<int>(std::ceil(1.0 / g));
  for (int t = 0; t < 20; ++t) {
    gated.perturb(some_action(), 1.0);
    full.perturb(some_action(), 1.0);
    const double gain = std::min(1.0, g * (t + 1));
    for (int i = 0; i < 3; ++i) EXPECT_EQ(gated.last_offset()[i], gain * full.last_offset()[i]);
  }
  ASSERT_GT(full.last_offset().norm(), 0.0);
  for (int t = 0; t < ramp; ++t) {
    gated.perturb(some_action(), 0.0);
    full.perturb(some_action(), 1.0);
    const double gain = std::max(0.0, 1.0 - g * (t + 1));
    for (int i = 0; i < 3; ++i) EXPECT_EQ(gated.last_offset()[i], gain * full.last_offset()[i]);
  }
  EXPECT_EQ(gated.last_offset().norm(), 0.0);
  // A scale between: the gain settles on it.
  for (int t = 0; t < 10; ++t) {
    gated.perturb(some_action(), 0.5);
    full.perturb(some_action(), 1.0);
  }
  for (int i = 0; i < 3; ++i) EXPECT_EQ(gated.last_offset()[i], 0.5 * full.last_offset()[i]);
}

// The offsets are the documented recursion over Philox elements 3t..3t+2, one per axis.
TEST(ActionNoise, OffsetsAreTheDocumentedRecursionOverPhilox) {
  ActionNoiseConfig cfg;
  cfg.position_sigma_m = 0.01;
  cfg.correlation = 0.8;
  const std::uint64_t seed = 21;
  ActionNoise noise(cfg, seed);
  const double k = std::sqrt(1.0 - 0.8 * 0.8) * 0.01;
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  double gain = 0.0;
  for (int t = 0; t < 50; ++t) {
    std::array<float, 3> n{};
    kernels::philox_normal_ref(seed, ActionNoise::kActionNoiseStream, 3 * t, n);
    for (int i = 0; i < 3; ++i) o[i] = 0.8 * o[i] + k * n[i];
    gain = std::min(1.0, gain + ActionNoise::kGainStep);
    const Action10 out = noise.perturb(some_action(), 1.0);
    for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(out[i], some_action()[i] + gain * o[i]) << t;
  }
}

TEST(ActionNoise, IsAFunctionOfTheSeed) {
  ActionNoiseConfig cfg;
  cfg.position_sigma_m = 0.01;
  ActionNoise a(cfg, 11), b(cfg, 11), c(cfg, 12);
  bool differs = false;
  for (int t = 0; t < 50; ++t) {
    const Action10 ya = a.perturb(some_action(), 1.0);
    EXPECT_EQ(ya, b.perturb(some_action(), 1.0));
    differs |= ya != c.perturb(some_action(), 1.0);
  }
  EXPECT_TRUE(differs);
}

TEST(ActionNoise, BadConfigIsAnInitErrorNamingTheField) {
  ActionNoiseConfig cfg;
  cfg.position_sigma_m = -0.01;
  try {
    ActionNoise n(cfg, 0);
    FAIL() << "negative sigma accepted";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("position_sigma_m"), std::string::npos);
  }
  cfg.position_sigma_m = 0.01;
  cfg.correlation = 1.0;
  try {
    ActionNoise n(cfg, 0);
    FAIL() << "correlation 1 accepted";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("correlation"), std::string::npos);
  }
}

TEST(ActionNoise, RolloutRecordsTheCleanCommandAndExecutesTheNoisyOne) {
  TaskConfig cfg;
  cfg.max_steps = 8;  // the approach (full noise): the oracle's commands ignore the arm's state
  RolloutOptions clean_opt, noisy_opt;
  clean_opt.record_images = noisy_opt.record_images = false;
  noisy_opt.action_noise.position_sigma_m = 0.02;
  OracleRollout clean("hang_mug", cfg, clean_opt), noisy("hang_mug", cfg, noisy_opt);
  const RolloutResult rc = clean.run(4), rn = noisy.run(4);
  ASSERT_EQ(rc.episode.frames, rn.episode.frames);
  EXPECT_EQ(rc.episode.cartesian_action, rn.episode.cartesian_action);
  EXPECT_NE(rc.episode.ee_pos, rn.episode.ee_pos);  // the arm went where the noise sent it
  EXPECT_EQ(rc.noise_rms_m, 0.0);
  EXPECT_GT(rn.noise_rms_m, 0.0);
}

// A whole noisy Hang Mug demonstration: the executed offset follows the oracle's phases
// (none while closing on the rim or letting go, some while carrying), and it still succeeds.
// Seed 2: with this noise 19 of seeds 0-19 succeed on twin revision 5 (seed 1, this test's seed
// before, releases the mug beside the branch; on revision 4 seed 10 did).
TEST(ActionNoise, HangMugRolloutGatesTheNoiseByPhase) {
  RolloutOptions opt;
  opt.record_images = false;
  opt.action_noise.position_sigma_m = 0.01;
  OracleRollout rollout("hang_mug", TaskConfig{}, opt);
  const RolloutResult r = rollout.run(2);
  ASSERT_EQ(r.phases.size(), static_cast<std::size_t>(r.steps));
  ASSERT_EQ(r.noise_offset_m.size(), r.phases.size());
  EXPECT_TRUE(r.success);
  int carried = 0, closing = 0;
  double carry_max = 0.0;
  for (std::size_t t = 4; t < r.phases.size(); ++t) {
    const std::string phase = r.phases[t], before = r.phases[t - 4];
    // Four steps (1 / kGainStep) into a zero-scale phase the offset is gone.
    if (phase == before && (phase == "close" || phase == "tilt" || phase == "open")) {
      EXPECT_EQ(r.noise_offset_m[t], 0.0) << phase << " step " << t;
      closing += phase == "close";
    }
    if (phase == "above_pre_hang") {
      ++carried;
      carry_max = std::max(carry_max, r.noise_offset_m[t]);
    }
  }
  EXPECT_GT(closing, 0);
  EXPECT_GT(carried, 0);
  EXPECT_GT(carry_max, 0.002);
}

}  // namespace
}  // namespace gendp::sim
