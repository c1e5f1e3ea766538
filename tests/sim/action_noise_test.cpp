#include "sim_bullet/action_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/init_error.h"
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
  std::vector<double> x;
  for (int t = 0; t < n; ++t) {
    const Action10 out = noise.perturb(some_action(), 1.0);
    // Only the position moves; rotation and gripper are the oracle's.
    for (int i = 3; i < 10; ++i) ASSERT_EQ(out[i], some_action()[i]);
    if (t >= 100) x.push_back(out[0] - some_action()[0]);
  }
  double mean = 0, var = 0, lag = 0;
  for (double v : x) mean += v;
  mean /= x.size();
  for (std::size_t i = 0; i < x.size(); ++i) {
    var += (x[i] - mean) * (x[i] - mean);
    if (i > 0) lag += (x[i] - mean) * (x[i - 1] - mean);
  }
  const double sd = std::sqrt(var / x.size());
  EXPECT_NEAR(sd, 0.01, 0.001);
  EXPECT_NEAR(lag / var, 0.9, 0.02);
  EXPECT_NEAR(mean, 0.0, 0.002);
}

TEST(ActionNoise, GainFollowsThePhaseScaleWithoutJumps) {
  ActionNoiseConfig cfg;
  cfg.position_sigma_m = 0.02;
  ActionNoise noise(cfg, 3);
  // Scale 0 from the start: the clean action, bit for bit.
  for (int t = 0; t < 5; ++t) {
    const Action10 out = noise.perturb(some_action(), 0.0);
    EXPECT_EQ(out, some_action());
  }
  for (int t = 0; t < 20; ++t) noise.perturb(some_action(), 1.0);
  EXPECT_GT(noise.last_offset().norm(), 0.0);
  // Back to scale 0: the offset is gone after 1 / kGainStep steps, and shrinks on the way.
  const int ramp = static_cast<int>(std::ceil(1.0 / ActionNoise::kGainStep));
  for (int t = 0; t < ramp; ++t) noise.perturb(some_action(), 0.0);
  EXPECT_EQ(noise.last_offset().norm(), 0.0);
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
  EXPECT_THROW(ActionNoise(cfg, 0), InitError);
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

}  // namespace
}  // namespace gendp::sim
