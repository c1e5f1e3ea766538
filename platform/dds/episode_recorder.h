#pragma once
// Demonstrations over DDS into episode files (`gendp record`): subscribes every view's colour
// and depth (and the twin's label images when asked), camera info and pose, the joint states,
// the EE pose, the robot base pose and the commanded action chunks, and assembles the frames
// of one episode in the authors' layout (platform/episode_file.h).
//
// A frame is one stamp at which every required stream (each view's images, joint states, EE
// pose) has a valid sample with exactly that stamp, and every view's calibration and the base
// pose are known. Frames are kept in stamp order; a stamp still incomplete when a newer one
// completes is dropped and counted. Invalid messages are rejected and counted.
//
// Per frame at stamp t (one arm):
//   observations/joint_pos       the arm's joints then the gripper width (sum of the fingers)
//   observations/full_joint_pos  rt/joint_states positions as published (arm, then fingers)
//   observations/joint_vel       its velocities (zeros when the driver sends none)
//   observations/ee_pos          EE pose: xyz, Euler xyz (core/rotation_repr.h), gripper width
//   observations/ee_vel          finite difference of the EE pose over the stamps (0 first)
//   robot_base_pose_in_world     the latest rt/robot_base_pose
//   cartesian_action             the commanded step due at t of the newest valid chunk
//                                computed at or before t (xyz, Euler xyz, gripper); where no
//                                chunk's step is due (the arm held) the frame's own EE pose
//   joint_action                 the next frame's joint_pos (the joint targets are the
//                                driver's; the last frame repeats its own)
// Episodes: a stamp that goes back, or jumps ahead by more than episode_gap_s, starts a new
// episode (the twin offsets episode e by 1000 e s); take_episode() hands a finished one over.
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "platform/dds/action_chunk.h"
#include "platform/dds/dds_participant.h"
#include "platform/dds/dds_topic.h"
#include "platform/dds/dds_types.h"
#include "platform/dds/message_validation.h"
#include "platform/episode_file.h"

namespace gendp::dds {

struct EpisodeRecorderConfig {
  std::vector<std::string> views;  // the field config's views
  int height = 0, width = 0;
  bool labels = false;  // record the twin's part / instance label images
  int joint_count = 9;  // positions on rt/joint_states
  int arm_joints = 7;   // the first ones are the arm's, the rest the fingers
  double episode_gap_s = 5.0;
  bool sim = false;  // the file's `sim` attribute
};

struct RecorderCounts {
  std::int64_t frames = 0, dropped_incomplete = 0, chunks = 0, episodes = 0;
  RejectCounts messages;
  std::string report() const;
};

class EpisodeRecorder {
 public:
  EpisodeRecorder(const DdsParticipant& participant, const EpisodeRecorderConfig& config);
  ~EpisodeRecorder();
  // Takes every received sample; returns how many were taken.
  int poll();
  // Waits up to timeout_s for image data (then poll()).
  bool wait(double timeout_s);
  // Frames of the episode being recorded.
  std::int64_t current_frames() const;
  // A finished episode (a stamp jump started the next one), if any.
  bool has_finished_episode() const { return !finished_.empty(); }
  // The oldest finished episode or, when none and final is true, the current one (ended
  // now; empty Episode with frames 0 when there is none).
  Episode take_episode(bool final = false);
  const RecorderCounts& counts() const { return counts_; }

 private:
  struct Frame;
  struct Impl;
  void complete(std::int64_t stamp_ns);
  void close_current();
  Episode build(std::vector<Frame>& frames);

  EpisodeRecorderConfig config_;
  std::unique_ptr<Impl> impl_;
  std::map<std::int64_t, std::unique_ptr<Frame>> pending_;  // by stamp (ns)
  std::vector<Frame> current_;
  std::deque<Episode> finished_;
  std::vector<ActionChunk> chunks_;
  std::optional<std::uint64_t> last_sequence_;
  RecorderCounts counts_;
};

}  // namespace gendp::dds
