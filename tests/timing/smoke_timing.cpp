// Self-check of the timing protocol: a loop whose work does not depend on the frame must
// show (near) zero instruction spread, a data-dependent one must not be hidden.
#include <cstdio>
#include <cstdlib>

#include "tests/timing/timing_frames.h"

int main() {
  gendp::timing::declare_spread_limit(0.5);
  volatile float acc = 0;
  for (int frame = 0; frame < 5; ++frame) {
    char label[32];
    std::snprintf(label, sizeof label, "frame %d", frame);
    gendp::timing::measure_frame(label, [&] {
      for (int i = 0; i < 100000; ++i) acc = acc + static_cast<float>(i ^ frame);
    });
  }
  return 0;
}
