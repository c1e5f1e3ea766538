#include "platform/dds/arm_bridge.h"

#include <algorithm>

#include "platform/dds/dds_topic.h"

namespace gendp::dds {

ArmBridge::ArmBridge(ArmInterface& arm, const ArmBridgeConfig& config)
    : arm_(arm), config_(config), watchdog_(config.hold_timeout_s) {
  targets_.resize(static_cast<std::size_t>(config.limits.arms));
}

Verdict ArmBridge::receive(const ActionChunkMsg& m, double wall_now) {
  const Verdict v = validate_action_chunk(m, config_.limits, last_sequence_);
  counts_.add(v);
  if (!v.ok) return v;
  last_sequence_ = m.sequence_id;
  current_ = decode_action_chunk(m);
  watchdog_.valid_chunk(wall_now);
  return v;
}

TickAction ArmBridge::tick(double exec_time, double wall_now) {
  int k = -1;
  if (current_ && !watchdog_.expired(wall_now)) k = current_->step_at(exec_time);
  if (k < 0) {
    if (executing_ && watchdog_.expired(wall_now)) {
      ++watchdog_holds_;
      max_hold_latency_ = std::max(max_hold_latency_, wall_now - watchdog_.last_valid());
    }
    executing_ = false;
    arm_.hold();
    ++held_;
    return TickAction::kHeld;
  }
  for (int a = 0; a < current_->arms; ++a)
    targets_[static_cast<std::size_t>(a)] = current_->at(k, a);
  arm_.command(targets_);
  executing_ = true;
  ++executed_;
  return TickAction::kExecuted;
}

ArmBridgeNode::ArmBridgeNode(const DdsParticipant& participant, ArmInterface& arm,
                             const ArmBridgeConfig& config, const StreamQos& qos)
    : bridge_(arm, config),
      reader_(std::make_unique<DdsReader<ActionChunkMsg>>(participant, kActionChunkTopic, qos)) {}

ArmBridgeNode::~ArmBridgeNode() = default;

int ArmBridgeNode::poll(double wall_now) {
  return reader_->take(
      [&](const ActionChunkMsg& m, const dds_sample_info_t&) { bridge_.receive(m, wall_now); });
}

bool ArmBridgeNode::wait(double timeout_s) {
  return reader_->wait(timeout_s);
}

}  // namespace gendp::dds
