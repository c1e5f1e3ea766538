#pragma once
// The policy side of the bridge (`gendp deploy`): subscribes to every view's colour and depth
// (and the twin's label images when the backbone needs them), camera info and pose, and the
// joint states; keeps the latest valid sample of each (invalid ones are rejected and counted);
// takes the views of one instant; runs the observation pipeline and, every replan_every used
// instants, the static policy step; publishes action chunks.
//
// Instants: none is decided before every view's camera info and pose arrived (kWaiting). An
// instant is the newest stamp seen on the required streams. It is evaluated when
// every stream has reached it (within max_skew_s) or, incomplete, when a newer instant appears
// or grace_s of wall time passed; check_views (view_sync.h) then decides, with "now" = the
// instant: views further apart than max_skew_s or older than max_age_s are not used, the step
// is skipped and counted (so a dropped image sample costs one skipped step, never a stale view).
//
// Chunks: a policy step's n_action_steps rows are published with execution_start = the
// instant; each following used instant republishes the rows still due (a new sequence id:
// the arm's watchdog is fed every instant) until the next replan.
//
// Episodes: an instant more than episode_gap_s after the previous one, or more than that
// before it (the robot side restarted its clock), starts a new episode: the frame history
// and the plan are dropped (a stale plan or frame of the last episode is never used) and the
// step index restarts at 0. Step noise follows gendp eval's rule, (seed + episode) * 1009 +
// step index, so a twin-node run of seeds seed, seed + 1, ... samples the same noise as the
// in-process evaluation of those seeds.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/executor.h"
#include "core/observation_pipeline.h"
#include "core/policy.h"
#include "platform/dds/action_chunk.h"
#include "platform/dds/dds_participant.h"
#include "platform/dds/dds_topic.h"
#include "platform/dds/dds_types.h"
#include "platform/dds/message_validation.h"
#include "platform/dds/view_sync.h"

namespace gendp::dds {

struct PolicyNodeConfig {
  std::vector<std::string> views;  // the field config's views, in its order
  int height = 0, width = 0;
  bool labels = false;      // subscribe the twin's part / instance label images
  int joint_dof = 9;        // positions on rt/joint_states (a Franka: 7 arm joints, 2 fingers)
  int model_positions = 0;  // the first ones the pipeline's robot set reads (0: joint_dof)
  ViewSyncConfig sync;
  double grace_s = 0.05;
  int replan_every = 0;  // 0: the policy's n_action_steps
  double step_period_s = 0.1;
  double episode_gap_s = 1.0;  // a jump of the instants by more than this: a new episode
  std::uint64_t seed = 0;      // the first episode's seed (step noise: see above)
};

enum class NodeStep { kNothingNew, kWaiting, kSkipped, kPublished, kFieldError, kPolicyError };

class PolicyNode {
 public:
  PolicyNode(const DdsParticipant& participant, const PolicyNodeConfig& config,
             ObservationPipeline& pipeline, const PolicyModel& model, PolicyData& data,
             Executor& executor);
  ~PolicyNode();

  // Takes every received sample (validated, the latest kept). Returns how many were taken.
  int poll();
  // Evaluates the newest instant if it is due (see above); wall_now: monotonic seconds.
  NodeStep step(double wall_now);

  const SyncCounts& sync_counts() const { return sync_; }
  const RejectCounts& reject_counts() const { return rejects_; }
  std::int64_t chunks_published() const { return chunks_; }
  std::int64_t policy_steps() const { return policy_steps_; }
  std::int64_t episodes() const { return episode_ + 1; }
  std::int64_t errors() const { return errors_; }
  bool cameras_ready() const;
  double last_policy_ms() const { return last_policy_ms_; }
  double last_field_ms() const { return last_field_ms_; }
  std::string report() const;

 private:
  struct Stream;
  struct View;
  void evaluate(double instant, double wall_now, NodeStep& out);
  void begin_episode(double instant);
  NodeStep run_step(double instant);

  PolicyNodeConfig config_;
  ObservationPipeline& pipeline_;
  const PolicyModel& model_;
  PolicyData& data_;
  Executor& executor_;
  std::vector<std::unique_ptr<View>> views_;
  std::unique_ptr<Stream> joints_;
  std::vector<Stream*> required_;
  std::vector<double> stamps_, q_;
  std::vector<ObservationView> obs_;
  std::vector<std::vector<float>> history_;
  int history_count_ = 0;
  std::unique_ptr<DdsWriter<ActionChunkMsg>> writer_;
  ActionChunk plan_;  // the latest policy step's rows
  int plan_offset_ = 0;
  bool have_plan_ = false;
  ActionChunkMessage out_;
  std::uint64_t sequence_ = 0;
  double last_instant_ = -1e300, pending_ = -1e300, pending_since_ = 0.0;
  double episode_start_ = 0.0;
  std::int64_t episode_ = -1;
  bool pending_open_ = false;
  SyncCounts sync_;
  RejectCounts rejects_;
  std::int64_t chunks_ = 0, policy_steps_ = 0, errors_ = 0;
  double last_policy_ms_ = 0.0, last_field_ms_ = 0.0;
};

}  // namespace gendp::dds
