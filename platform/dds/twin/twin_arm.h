#pragma once
// The Bullet twin as the arm side of the DDS bridge: command() executes one 10 Hz target
// through the task's 50 Hz controller (sim::Task::step: interpolation, IK, PD, 0.1 s of
// physics); hold() steps the same 0.1 s towards the TCP pose and gripper width measured when
// the hold began, so the arm stays where it was.
#include "platform/dds/arm_interface.h"
#include "sim_bullet/task.h"

namespace gendp::dds {

class TwinArm final : public ArmInterface {
 public:
  explicit TwinArm(sim::Task& task) : task_(task) {}
  int arms() const override { return 1; }
  ArmState state() override;
  void command(std::span<const ArmTarget> targets) override;
  void hold() override;
  std::int64_t held_steps() const { return held_; }

 private:
  sim::Task& task_;
  bool holding_ = false;
  sim::Action10 hold_target_{};
  std::int64_t held_ = 0;
};

}  // namespace gendp::dds
