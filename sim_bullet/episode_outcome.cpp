#include "sim_bullet/episode_outcome.h"

#include <algorithm>

namespace gendp::sim {

EpisodeSummary summarize_episode(std::span<const TraceRow> trace) {
  EpisodeSummary s;
  if (trace.empty()) return s;
  const double z0 = trace.front()[6];
  bool met = false;
  for (const auto& r : trace) {
    s.max_rise_m = std::max(s.max_rise_m, static_cast<double>(r[6]) - z0);
    met = met || r[7] > 0.5f;
  }
  s.final_rise_m = static_cast<double>(trace.back()[6]) - z0;
  s.left_table = s.final_rise_m < -kLeftTableM;
  if (trace.back()[7] > 0.5f) {
    s.outcome = EpisodeOutcome::kSuccess;
  } else if (met) {
    s.outcome = EpisodeOutcome::kMetThenLost;
  } else if (s.max_rise_m >= kLiftedM) {
    s.outcome = EpisodeOutcome::kLiftedNeverMet;
  } else {
    s.outcome = EpisodeOutcome::kNeverLifted;
  }
  return s;
}

const char* outcome_name(EpisodeOutcome o) {
  switch (o) {
    case EpisodeOutcome::kSuccess:
      return "success";
    case EpisodeOutcome::kNeverLifted:
      return "never_lifted";
    case EpisodeOutcome::kLiftedNeverMet:
      return "lifted_never_met";
    case EpisodeOutcome::kMetThenLost:
      return "met_then_lost";
  }
  return "unknown";
}

}  // namespace gendp::sim
