#pragma once
// The arm side of the bridge, without DDS: received chunks are validated (rejected ones are
// counted and never executed), the newest valid one becomes current, and every control tick
// either commands the step it says is due or holds.
//
//   receive(msg, wall_now)          validate_action_chunk against the limits and the last
//                                   accepted sequence id; a valid chunk feeds the watchdog
//   tick(exec_time, wall_now)       holds when the watchdog has expired (no valid chunk for
//                                   hold_timeout_s of wall time), there is no chunk, or none of
//                                   its steps is due at exec_time; else commands that step
// exec_time is on the chunks' clock (the twin: simulation time; a real robot: the shared
// wall clock); wall_now is this process's monotonic clock.
//
// ArmBridgeNode adds the DDS reader of rt/gendp/action_chunk.
#include <cstdint>
#include <memory>
#include <optional>

#include "platform/dds/arm_interface.h"
#include "platform/dds/arm_watchdog.h"
#include "platform/dds/dds_topic.h"
#include "platform/dds/dds_types.h"
#include "platform/dds/message_validation.h"

namespace gendp::dds {

struct ArmBridgeConfig {
  ChunkLimits limits;
  double hold_timeout_s = 0.2;
};

enum class TickAction { kExecuted, kHeld };

class ArmBridge {
 public:
  ArmBridge(ArmInterface& arm, const ArmBridgeConfig& config);

  Verdict receive(const ActionChunkMsg& m, double wall_now);
  TickAction tick(double exec_time, double wall_now);

  const ActionChunk* current() const { return current_ ? &*current_ : nullptr; }
  const RejectCounts& counts() const { return counts_; }
  const ArmWatchdog& watchdog() const { return watchdog_; }
  std::int64_t executed_ticks() const { return executed_; }
  std::int64_t held_ticks() const { return held_; }
  // Watchdog holds that followed executed steps, and the largest wall time from the last
  // valid chunk to the tick that held (the hold latency; <= hold timeout + one tick period).
  std::int64_t watchdog_holds() const { return watchdog_holds_; }
  double max_hold_latency_s() const { return max_hold_latency_; }

 private:
  ArmInterface& arm_;
  ArmBridgeConfig config_;
  ArmWatchdog watchdog_;
  RejectCounts counts_;
  std::optional<ActionChunk> current_;
  std::optional<std::uint64_t> last_sequence_;
  std::vector<ArmTarget> targets_;
  bool executing_ = false;
  std::int64_t executed_ = 0, held_ = 0, watchdog_holds_ = 0;
  double max_hold_latency_ = 0.0;
};

class DdsParticipant;
template <typename T>
class DdsReader;

class ArmBridgeNode {
 public:
  ArmBridgeNode(const DdsParticipant& participant, ArmInterface& arm, const ArmBridgeConfig& config,
                const StreamQos& qos = action_qos());
  ~ArmBridgeNode();
  // Takes every received chunk into the bridge; returns how many messages were taken.
  int poll(double wall_now);
  // Waits up to timeout_s for a chunk message to arrive (then poll()).
  bool wait(double timeout_s);
  ArmBridge& bridge() { return bridge_; }

 private:
  ArmBridge bridge_;
  std::unique_ptr<DdsReader<ActionChunkMsg>> reader_;
};

}  // namespace gendp::dds
