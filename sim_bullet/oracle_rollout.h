#pragma once
// One oracle demonstration, recorded in the authors' episode layout (spec §6).
//
// Per policy step t (10 Hz): observe (render the 4 views through sim::ViewRecorder, read the
// robot state), ask the task's oracle for the action, record both, then step the task. The
// episode ends when the oracle is done or after TaskConfig::max_steps; success is the task's
// criterion on the final state.
//
// With RolloutOptions::action_noise on (DART, sim_bullet/action_noise.h) the task executes
// the oracle's command plus a drifting TCP offset, while cartesian_action records the
// oracle's command: the label that leads back to its path (action_noise.h says where the
// oracles' measured-state decisions make that path depend on the noise).
//
// Recorded per frame (one arm):
//   cartesian_action (7)      commanded TCP xyz + Euler (static xyz) + gripper width (the
//                             oracle's command, without the injected noise)
//   joint_action (8)          the controller's IK joint target of the last 50 Hz tick + width
//                             (of the executed command, noise included)
//   observations/joint_pos (8)       7 arm joints + gripper width
//   observations/full_joint_pos (9)  7 arm joints + both finger joints
//   observations/joint_vel (9)       their velocities
//   observations/ee_pos (7)   measured TCP xyz + Euler + gripper width
//   observations/ee_vel (6)   TCP linear / angular velocity (finite difference over 0.1 s,
//                             zero on the first frame)
//   observations/robot_base_pose_in_world (4 x 4)
//   images: colour / depth / intrinsics / extrinsics of every camera.
// The render scene holds the table top, the robot's visual meshes posed by the simulated link
// poses, and the task's object meshes (colours jittered per seed by sim::jitter_colours);
// lighting is sim::jitter_lighting of the default per seed. Everything is a function of
// (task, config, seed), so the same seed gives bit-identical episode data.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "platform/episode_file.h"
#include "sim_bullet/action_noise.h"
#include "sim_bullet/camera_rig.h"
#include "sim_bullet/episode_trace.h"
#include "sim_bullet/rasterizer.h"
#include "sim_bullet/task.h"
#include "sim_bullet/twin_cameras.h"

namespace gendp::sim {

struct RolloutOptions {
  bool record_images = true;
  CameraRigConfig cameras;
  RasterizerConfig raster;
  ActionNoiseConfig action_noise;  // off by default
  // The oracle's grasp mode: -1 draws it per seed (seed % the task's modes, as the bundled
  // demonstrations), k >= 0 uses mode k for every seed (one grip and hang point: a policy's
  // target is then a function of the scene alone). The provenance records the mode either way.
  int grasp_mode = -1;
};

struct RolloutResult {
  bool success = false;
  int steps = 0;
  std::string instance;
  int grasp_mode = 0;
  double noise_rms_m = 0.0;  // RMS of the executed TCP offset over the episode (0: no noise)
  // Per step: the oracle's phase after computing the action, and the norm of the executed
  // TCP offset (m; all 0 without noise).
  std::vector<const char*> phases;
  std::vector<double> noise_offset_m;
  // Per step, after it: the rows a policy rollout traces (sim/episode_trace.h), so that the
  // oracle's and a policy's runs on the same seed compare (where the object sits in the hand).
  std::vector<TraceRow> trace;
  Episode episode;  // frames == steps (empty views when record_images is false)
};

class OracleRollout {
 public:
  // InitError for an unknown task name, a bad config, or a grasp mode its oracle lacks.
  OracleRollout(const std::string& task_name, const TaskConfig& config,
                const RolloutOptions& options = {});
  ~OracleRollout();
  RolloutResult run(std::uint64_t seed);
  Task& task() { return *task_; }

 private:
  int num_grasp_modes() const;  // the task's oracle's (seed % it when options_.grasp_mode < 0)

  std::string name_;
  RolloutOptions options_;
  std::unique_ptr<Task> task_;
  TwinCameras cameras_;
};

}  // namespace gendp::sim
