#pragma once
// An action chunk in C++ terms, and its conversion to and from the DDS message
// (gendp_msgs/ActionChunk) and the policy's decoded actions.
//
// Step k of the chunk is due at execution_start + k * step_period (the publisher's clock);
// step_at(t) is the step due at t: floor((t - start) / period) within [0, horizon), or -1.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/action_decoding.h"
#include "platform/dds/dds_types.h"

namespace gendp::dds {

struct ArmTarget {
  std::array<double, 3> position = {0.0, 0.0, 0.0};  // TCP, world frame, m
  std::array<double, 4> orientation_xyzw = {0.0, 0.0, 0.0, 1.0};
  double gripper = 0.0;  // opening width, m
};

struct ActionChunk {
  double stamp = 0.0;  // the observation instant it was computed from
  std::uint64_t sequence_id = 0;
  int arms = 1, horizon = 0;
  double execution_start = 0.0, step_period = 0.1;
  std::vector<ArmTarget> steps;  // horizon * arms, step-major

  const ArmTarget& at(int step, int arm) const {
    return steps[static_cast<std::size_t>(step * arms + arm)];
  }
  int step_at(double t) const;
};

// The policy's decoded rows (steps * arms ArmActions, step-major) as targets.
ArmTarget to_arm_target(const ArmAction& a);
// The 10-D action of one target (xyz, first two rotation columns, gripper), as the twin takes.
std::array<double, 10> to_action10(const ArmTarget& t);

// A validated message into a chunk (no checks here: validate_action_chunk first).
ActionChunk decode_action_chunk(const ActionChunkMsg& m);

// Owns the storage a message to write points into.
class ActionChunkMessage {
 public:
  void set(const ActionChunk& c);
  const ActionChunkMsg& msg() const { return msg_; }
  ActionChunkMsg& msg() { return msg_; }  // for tests that corrupt a message
  std::vector<ArmStepMsg>& storage() { return steps_; }

 private:
  ActionChunkMsg msg_{};
  std::vector<ArmStepMsg> steps_;
  char frame_id_[6] = "world";
};

}  // namespace gendp::dds
