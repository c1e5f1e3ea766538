#pragma once
// What happened in a closed-loop episode, from its per-step trace (PolicyEpisode::trace):
// where the manipulated object went and whether the task's criterion held at some step. The
// evaluation's failure breakdown; it reads the trace only, so it says nothing about why.
#include <array>
#include <span>

#include "sim_bullet/episode_trace.h"

namespace gendp::sim {

enum class EpisodeOutcome {
  kSuccess,         // the criterion holds after the last step
  kNeverLifted,     // the object never rose kLiftedM above where it started
  kLiftedNeverMet,  // lifted, but the criterion never held
  kMetThenLost,     // the criterion held at some step, not at the end
};

// Every outcome, in the order reports list them.
inline constexpr std::array<EpisodeOutcome, 4> kAllOutcomes = {
    EpisodeOutcome::kSuccess, EpisodeOutcome::kMetThenLost, EpisodeOutcome::kLiftedNeverMet,
    EpisodeOutcome::kNeverLifted};

// Rise of the object above its first traced height that counts as lifted (the oracles lift
// by 10 cm; a nudged or tipped object rises less).
inline constexpr double kLiftedM = 0.03;
// An object that ends this far below its first height has left the table (thrown by the
// physics, or pushed over the edge).
inline constexpr double kLeftTableM = 0.2;

struct EpisodeSummary {
  EpisodeOutcome outcome = EpisodeOutcome::kNeverLifted;
  double max_rise_m = 0.0;    // highest object z minus its first z
  double final_rise_m = 0.0;  // last object z minus its first z
  bool left_table = false;    // final_rise_m < -kLeftTableM
};

// Trace rows as PolicyEpisode::trace (sim_bullet/episode_trace.h; reads the object's height
// and the success column). An empty trace is kNeverLifted with zero rises.
EpisodeSummary summarize_episode(std::span<const TraceRow> trace);

// "success", "never_lifted", "lifted_never_met", "met_then_lost" (eval.json's spelling).
const char* outcome_name(EpisodeOutcome o);

}  // namespace gendp::sim
