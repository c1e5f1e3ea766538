#include "sim_bullet/episode_outcome.h"

#include <gtest/gtest.h>

#include <array>
#include <set>
#include <string>
#include <vector>

namespace gendp::sim {
namespace {

// A trace whose object is at the given heights, with success on the given steps.
std::vector<TraceRow> trace_of(const std::vector<float>& z, const std::vector<int>& success) {
  std::vector<TraceRow> t;
  for (std::size_t i = 0; i < z.size(); ++i)
    t.push_back({0.1f, 0.0f, 0.3f, 0.04f, 0.0f, 0.0f, z[i], static_cast<float>(success[i])});
  return t;
}

TEST(EpisodeOutcome, EachClassFromTheObjectsHeightsAndTheCriterion) {
  const auto never = summarize_episode(trace_of({0.01f, 0.02f, 0.035f}, {0, 0, 0}));
  EXPECT_EQ(never.outcome, EpisodeOutcome::kNeverLifted);  // rose 25 mm < 30 mm
  EXPECT_NEAR(never.max_rise_m, 0.025, 1e-6);

  const auto lifted = summarize_episode(trace_of({0.01f, 0.2f, 0.01f}, {0, 0, 0}));
  EXPECT_EQ(lifted.outcome, EpisodeOutcome::kLiftedNeverMet);
  EXPECT_NEAR(lifted.max_rise_m, 0.19, 1e-6);
  EXPECT_FALSE(lifted.left_table);

  const auto lost = summarize_episode(trace_of({0.01f, 0.2f, -5.0f}, {0, 1, 0}));
  EXPECT_EQ(lost.outcome, EpisodeOutcome::kMetThenLost);
  EXPECT_TRUE(lost.left_table);
  EXPECT_NEAR(lost.final_rise_m, -5.01, 1e-5);

  const auto ok = summarize_episode(trace_of({0.01f, 0.2f, 0.15f}, {0, 0, 1}));
  EXPECT_EQ(ok.outcome, EpisodeOutcome::kSuccess);
  EXPECT_STREQ(outcome_name(ok.outcome), "success");
  EXPECT_STREQ(outcome_name(lost.outcome), "met_then_lost");

  const auto empty = summarize_episode({});
  EXPECT_EQ(empty.outcome, EpisodeOutcome::kNeverLifted);
  EXPECT_EQ(empty.max_rise_m, 0.0);
}

// Reports iterate kAllOutcomes: it must hold each outcome once, each with its own name.
TEST(EpisodeOutcome, ReportListHasEveryOutcomeOnceWithItsOwnName) {
  std::set<std::string> names;
  std::set<int> values;
  for (const EpisodeOutcome o : kAllOutcomes) {
    names.insert(outcome_name(o));
    values.insert(static_cast<int>(o));
  }
  EXPECT_EQ(names.size(), kAllOutcomes.size());
  EXPECT_EQ(values.size(), kAllOutcomes.size());
  EXPECT_EQ(names.count("unknown"), 0u);
  EXPECT_EQ(*values.begin(), 0);
  EXPECT_EQ(*values.rbegin(), static_cast<int>(kAllOutcomes.size()) - 1);
}

}  // namespace
}  // namespace gendp::sim
