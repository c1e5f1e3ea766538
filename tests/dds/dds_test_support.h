#pragma once
// Shared by the DDS tests: a valid action chunk, a recording fake arm, a loopback domain.
#include <chrono>
#include <vector>

#include "platform/dds/action_chunk.h"
#include "platform/dds/arm_interface.h"

namespace gendp::dds::test {

inline ActionChunk valid_chunk(std::uint64_t seq, double start, int horizon = 8, int arms = 1) {
  ActionChunk c;
  c.stamp = start;
  c.sequence_id = seq;
  c.arms = arms;
  c.horizon = horizon;
  c.execution_start = start;
  c.step_period = 0.1;
  for (int k = 0; k < horizon * arms; ++k) {
    ArmTarget t;
    t.position = {0.1 + 0.01 * k, -0.2, 0.3};
    t.orientation_xyzw = {1.0, 0.0, 0.0, 0.0};
    t.gripper = 0.04;
    c.steps.push_back(t);
  }
  return c;
}

class FakeArm final : public ArmInterface {
 public:
  int arms() const override { return 1; }
  ArmState state() override { return {}; }
  void command(std::span<const ArmTarget> targets) override { commands.push_back(targets.front()); }
  void hold() override { ++holds; }
  std::vector<ArmTarget> commands;
  int holds = 0;
};

inline double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace gendp::dds::test
