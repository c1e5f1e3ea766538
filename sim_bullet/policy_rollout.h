#pragma once
// A closed-loop episode in the twin driven by the static runtime: the same
// ObservationPipeline and policy_step that run on the robot, fed by the twin's cameras.
//
// Per policy step t (10 Hz), as Diffusion Policy executes a chunk: when t is a multiple of
// n_action_steps, the fields of frames t - 1 and t (frame 0 repeated at the start, as the
// training windows pad) go through the encoder and the sampler, and the chunk's
// n_action_steps rows are executed one per step through the task's 50 Hz controller. Every
// step renders (as the demonstrations did); fields are built only for the frames a chunk reads. A
// step whose perception or policy reports an error is counted and the arm holds the last commanded
// action (never NaN actions).
//
// The episode runs TaskConfig::max_steps (400) and success is the criterion on the final state,
// as spec §7 states it; with stable_success_steps > 0 it ends early once the criterion has
// held for that many consecutive steps (faster, slightly more lenient).
// Noise seed of the chunk at step t: seed * 1009 + t, so a (policy, seed) pair gives the same
// episode on every run and thread count.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/executor.h"
#include "core/feature_backbone.h"
#include "core/observation_pipeline.h"
#include "core/policy.h"
#include "platform/episode_file.h"
#include "sim_bullet/episode_trace.h"
#include "sim_bullet/task.h"
#include "sim_bullet/twin_cameras.h"

namespace gendp::sim {

struct PolicyRolloutOptions {
  CameraRigConfig cameras;
  RasterizerConfig raster;
  int stable_success_steps = 0;
  // Keep every step's colour image of this view (videos); -1 = none.
  int video_view = -1;
  // Keep the first frame's field and colour images (semantic-field pictures).
  bool keep_first_field = false;
  // The task's oracle (sim/task_oracle.h) takes the arm for the rest of the episode this many
  // policy steps after the policy's grasp has lifted the object kTakeoverRiseM, or earlier at
  // the first step the policy commands the gripper open (> kTakeoverOpenM) while holding it,
  // i.e. just before it would let go (take_over_holding: the object measured in the hand);
  // -1 = never. At 0, success says whether the policy's grasps can be completed at all; at
  // larger delays, from how far into the carry the policy's states can still be recovered.
  int oracle_takeover = -1;
  // Instead of oracle_takeover: the oracle takes the arm at this step of the episode whatever
  // the policy has done by then: with the object in the hand as above (first lifting it clear
  // of the table if it is not yet), otherwise with a fresh grasp of the object where it lies
  // (take_over_grasping). Recovery data for the approach and the grasp, which a takeover
  // after the lift never labels. -1 = never.
  int oracle_takeover_at_step = -1;
  // The grasp mode of a takeover's oracle (TaskOracle::take_over): -1 = the one nearest the
  // hand; >= 0 = that mode, as the demonstrations a policy was trained on (gendp collect
  // --grasp-mode), so that recovery data grasps and hangs as they do.
  int takeover_grasp_mode = -1;
  // With a takeover, record the frames from it on as a demonstration (PolicyEpisode::demo,
  // the authors' layout, the oracle's commands as the actions), ending where the oracle is
  // done as its own demonstrations do: DAgger-style recovery data from the states the policy
  // itself reaches.
  bool record_takeover = false;
};

// Rise of the held object that starts the takeover delay (oracle_takeover).
inline constexpr double kTakeoverRiseM = 0.05;
// A commanded gripper width above this while holding is the policy letting go.
inline constexpr double kTakeoverOpenM = 0.02;

// Wall times of one episode's stages, ms, one entry per computed frame (fields) or chunk.
struct StageTimes {
  std::vector<double> features, field, encoder, denoise;
};

struct PolicyEpisode {
  std::uint64_t seed = 0;
  std::string instance;
  std::array<double, 2> object_xy = {0.0, 0.0};  // what reset drew (for failure analysis)
  double object_yaw = 0.0;
  bool success = false;
  int first_success_step = -1;  // first step after which success() held; -1: never
  int takeover_step = -1;       // oracle_takeover: the first step the oracle commanded; -1: none
  Episode demo;  // record_takeover: the frames from takeover_step on (frames 0 without one)
  int steps = 0;
  int chunks = 0;
  int failed_steps = 0;  // perception or policy errors (the arm held)
  int ik_misses = 0;     // 50 Hz ticks whose IK did not converge (a target out of reach)
  // The grasp assist still holds the object after the last step: the criterion of spec §7
  // (where the object is) can be met by an object the hand holds there: a Hang Mug "success"
  // with the mug never let go of (Insert Pencil's oracle holds the pencil in the sharpener to
  // the end, so there it is the rule).
  bool held_at_end = false;
  std::string first_error;
  StageTimes times;
  // Per step, after it (sim/episode_trace.h; failure analysis: where the object went; a few KB
  // per episode).
  std::vector<TraceRow> trace;
  std::vector<std::vector<std::uint8_t>> video;  // per step: height x width x 3 RGB
  int video_height = 0, video_width = 0;
  std::vector<float> first_field;                       // (3 + S) x N of frame 0
  std::vector<std::vector<std::uint8_t>> first_colors;  // per field view, frame 0 RGB
};

class PolicyRollout {
 public:
  // The policy's config must match the pipeline's field (N, 3 + S) and the task's arms
  // (InitError). backbone may be null without semantics; model, backbone and executor must
  // outlive this object.
  PolicyRollout(const std::string& task_name, const TaskConfig& task_config,
                const PolicyModel& model, const ObservationPipelineConfig& pipeline,
                FeatureBackbone* backbone, std::span<const float> reference_descriptors,
                Executor& executor, const PolicyRolloutOptions& options = {});
  ~PolicyRollout();

  PolicyEpisode run(std::uint64_t seed);
  // Videos on (the options' video_view) or off for the next runs.
  void record_video(bool on) { video_on_ = on; }
  // The takeover delay of the next runs (PolicyRolloutOptions::oracle_takeover); InitError
  // while the other kind of takeover is on (they exclude each other).
  void set_oracle_takeover(int delay_steps);
  // The takeover step of the next runs (PolicyRolloutOptions::oracle_takeover_at_step); the
  // same InitError.
  void set_oracle_takeover_at_step(int step);
  Task& task() { return *task_; }
  const ObservationPipeline& pipeline() const { return *pipeline_; }
  // The views of the last computed frame (pictures).
  std::span<const ObservationView> last_views() const { return views_; }
  // The field views' cameras as recorded (pictures).
  const std::vector<gendp::CameraModel>& cameras() const { return recorded_cameras_; }

 private:
  // Renders and builds the field of the current state into fields_[slot]; false on error.
  bool observe(int slot, PolicyEpisode& ep);

  const PolicyModel& model_;
  Executor& executor_;
  PolicyRolloutOptions options_;
  std::unique_ptr<Task> task_;
  TwinCameras cameras_;
  std::vector<gendp::CameraModel> recorded_cameras_;  // as an episode file carries them
  std::vector<int> view_index_;                       // field view -> rig camera
  Eigen::Isometry3d base_ = Eigen::Isometry3d::Identity();
  std::shared_ptr<const RobotModel> robot_model_;
  std::unique_ptr<RobotSet> robots_;
  std::unique_ptr<ObservationPipeline> pipeline_;
  std::unique_ptr<PolicyData> data_;
  std::vector<ObservationView> views_;
  std::vector<std::vector<float>> fields_;  // n_obs_steps frames, oldest first
  std::vector<double> q_;
  bool video_on_ = true;
};

}  // namespace gendp::sim
