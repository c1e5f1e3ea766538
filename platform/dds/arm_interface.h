#pragma once
// The arm side of the DDS bridge: what gendp needs from an arm, whatever drives it. The Bullet
// twin is one implementation (platform/dds/twin/twin_arm.h); a real arm's driver is another
// (README.md, "Cyclone DDS": how a driver plugs in).
//
// The bridge (platform/dds/arm_bridge.h) calls command() once per control tick with the
// targets the current chunk says are due, or hold() when there is no valid, fresh chunk;
// state() feeds the joint-state and end-effector streams. Calls come from one thread.
#include <span>
#include <string>
#include <vector>

#include "platform/dds/action_chunk.h"

namespace gendp::dds {

struct ArmState {
  std::vector<std::string>
      joint_names;  // every arm's joints then gripper, as the driver names them
  std::vector<double> position, velocity;
  std::vector<ArmTarget> end_effectors;  // measured TCP pose and gripper width, per arm
};

class ArmInterface {
 public:
  virtual ~ArmInterface() = default;
  virtual int arms() const = 0;
  virtual ArmState state() = 0;
  // Move toward targets (one per arm, world frame): the due step of a validated chunk. The
  // driver interpolates between successive targets at its own rate (the twin: 50 Hz IK). A
  // target may be half a turn about the TCP z from the previous one (policies trained with
  // train.symmetric_gripper give each grasp of the symmetric gripper one rotation, which jumps
  // by pi where the TCP x axis crosses a reference plane): a driver tracks whichever of the
  // target and its half-turn is nearer, core/gripper_symmetry.h, as the twin's controller does.
  virtual void command(std::span<const ArmTarget> targets) = 0;
  // No valid chunk is due: keep the current position (a real arm: its hold / brake mode).
  virtual void hold() = 0;
};

}  // namespace gendp::dds
