#pragma once
// Shared protocol of the callgrind timing programs (make timing-check). A program does its
// init once, then for each frame calls measure_frame(label, fn): the counters are zeroed,
// fn runs, and callgrind dumps a part file labelled with the frame. Outside valgrind the
// macros are no-ops and the program just runs (so it is also a smoke test).
#include <valgrind/callgrind.h>

#include <cstdio>

namespace gendp::timing {

// Printed once so run.py knows what this program promises: the largest allowed
// (max - min) / median spread of instructions across frames, in percent (< 0: report only).
inline void declare_spread_limit(double percent) {
  std::printf("timing-spread-limit-percent %.3f\n", percent);
}

template <class Fn>
void measure_frame(const char* label, Fn&& fn) {
  CALLGRIND_ZERO_STATS;
  fn();
  CALLGRIND_DUMP_STATS_AT(label);
}

}  // namespace gendp::timing
