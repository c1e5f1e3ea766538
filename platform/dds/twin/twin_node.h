#pragma once
// The Bullet twin as the robot over Cyclone DDS (`gendp twin-node`, and the DDS tests that
// need a twin): per 10 Hz step it renders and publishes the 4 camera streams (colour, depth,
// and the twin's label images for the simulated backbone), the joint states (the arm's
// joints then both fingers, as a Franka driver publishes them) and the TCP pose, all stamped
// with simulation time; camera info, camera poses and the robot base pose once per episode
// (transient local). It then waits for an action chunk whose steps cover this instant and
// executes the due step through the twin's 50 Hz controller (platform/dds/arm_bridge.h:
// validated, watchdog); with none it holds position.
//
// Lock step: the simulation does not advance while it waits, so a slow policy slows the twin
// instead of changing the result, within the watchdog: the wait ends at the latest
// hold_timeout_s after the last valid chunk (or step_timeout_s after the instant was
// published when no chunk came yet); then the tick holds (watchdog expired) or executes.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "platform/dds/arm_bridge.h"
#include "platform/dds/dds_participant.h"

namespace gendp::dds {

struct TwinNodeConfig {
  std::string task = "hang_mug", split = "test";
  std::string fixture = "train";        // sim::TaskConfig::fixture
  std::string object_yaw = "default";   // sim::TaskConfig::object_yaw
  int max_steps = 0;                    // 0: the task's own limit
  bool labels = true;                   // publish the twin's part / instance label images
  double hold_timeout_s = 0.2;          // the arm's watchdog
  double first_chunk_timeout_s = 10.0;  // per instant, before the episode's first chunk
  // The twin's cameras (sim_bullet/camera_rig.h camera_rig_preset: "front" or "around"): the
  // rig a policy's demonstrations were rendered with; the poses go out on the camera topics.
  std::string camera_rig = "front";
};

struct TwinEpisodeResult {
  std::uint64_t seed = 0;
  bool success = false;
  int steps = 0;
  std::int64_t executed = 0, held = 0, watchdog_holds = 0;
  double max_hold_latency_s = 0.0;          // last valid chunk -> the tick that held (wall time)
  std::string chunk_counts;                 // RejectCounts::report()
  std::vector<double> final_arm_positions;  // the arm's joints after the last step
};

class TwinNode {
 public:
  TwinNode(const DdsParticipant& participant, const TwinNodeConfig& config);
  ~TwinNode();
  // Waits until rt/robot_base_pose has a subscriber (the policy side); false after timeout_s.
  // run_episode then publishes the calibration and waits (up to first_chunk_timeout_s) for
  // every stream's subscriber before its first instant.
  bool wait_for_subscriber(double timeout_s);
  // Runs one episode (the seed's scene); episode index e offsets the stamps by 1000 e s so
  // they never go back in time. stop (optional) ends the episode early when set.
  TwinEpisodeResult run_episode(std::uint64_t seed, int episode_index,
                                const std::atomic<bool>* stop = nullptr);
  // Valid chunks received so far (all episodes); readable from other threads.
  std::int64_t chunks_received() const { return chunks_received_.load(); }
  const ArmBridge& bridge() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<std::int64_t> chunks_received_{0};
};

}  // namespace gendp::dds
