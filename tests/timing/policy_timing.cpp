// Instructions of one policy step (cpu preset, DDIM with a short schedule, one thread) for 20
// different observations: the spread must stay within 1 % -- apart from the ball query's
// neighbour search and FPS's bucket skipping, the step's control flow does not depend on the
// data (make timing-check; tests/timing/timing_frames.h).
#include <cstdio>
#include <memory>
#include <vector>

#include "core/policy.h"
#include "tests/support/policy_test_data.h"
#include "tests/timing/timing_frames.h"

int main() {
  using namespace gendp;
  timing::declare_spread_limit(1.0);
  PolicyConfig c = PolicyConfig::cpu();
  c.diffusion.num_inference_steps = 4;
  c.threads = 1;
  PolicyModel model(c, PolicyWeights::from_tensors(c, test::test_action_normalizer(c),
                                                   test::random_policy_tensors(c, 8)));
  PolicyData data(model);
  SerialExecutor serial;
  std::vector<std::vector<float>> obs;
  for (int i = 0; i < 21; ++i) obs.push_back(test::random_field(c, 500 + i));
  int failed = 0;
  for (int frame = 0; frame < 20; ++frame) {
    const float* frames[2] = {obs[frame].data(), obs[frame + 1].data()};
    char label[32];
    std::snprintf(label, sizeof label, "observation %d", frame);
    timing::measure_frame(label, [&] {
      failed += !policy_step(model, data, frames, static_cast<std::uint64_t>(frame), serial).ok();
    });
  }
  if (failed) std::printf("%d policy steps failed\n", failed);
  return failed ? 1 : 0;
}
