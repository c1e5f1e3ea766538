#include "sim_bullet/policy_rollout.h"

#include <algorithm>
#include <chrono>

#include "core/arm_pose_command.h"
#include "core/init_error.h"
#include "core/robot_model.h"
#include "sim_bullet/arm_controller.h"
#include "sim_bullet/demo_frame_recorder.h"
#include "sim_bullet/privileged_state.h"
#include "sim_bullet/task_hang_mug.h"  // to_isometry
#include "sim_bullet/task_oracle.h"

namespace gendp::sim {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

bool same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() < 1e-12;
}

}  // namespace

PolicyRollout::PolicyRollout(const std::string& task_name, const TaskConfig& task_config,
                             const PolicyModel& model, const ObservationPipelineConfig& pipeline,
                             FeatureBackbone* backbone,
                             std::span<const float> reference_descriptors, Executor& executor,
                             const PolicyRolloutOptions& options)
    : model_(model),
      executor_(executor),
      options_(options),
      task_(make_task(task_name, task_config)),
      cameras_(task_config.robot_urdf.empty() ? default_robot_urdf() : task_config.robot_urdf,
               options.cameras, options.raster) {
  const PolicyConfig& pc = model.config();
  const SemanticFieldConfig& fc = pipeline.field;
  if (pc.arms != 1) {
    throw InitError("eval: the policy has " + std::to_string(pc.arms) +
                    " arms; the twin's tasks have 1");
  }
  if (pc.encoder.num_points != fc.num_points || pc.encoder.in_channels != fc.output_channels()) {
    throw InitError("eval: policy encoder reads " + std::to_string(pc.encoder.in_channels) + " x " +
                    std::to_string(pc.encoder.num_points) + " fields, the field config makes " +
                    std::to_string(fc.output_channels()) + " x " + std::to_string(fc.num_points));
  }
  if (pc.n_obs_steps < 1 || pc.n_action_steps < pc.n_obs_steps - 1) {
    throw InitError("eval: n_action_steps must be >= n_obs_steps - 1");
  }
  // The cameras as an episode file carries them (matrices -> core camera model), so eval sees
  // exactly what training's field precompute saw.
  for (const std::string& view : fc.views) {
    const auto& rig = cameras_.cameras();
    const auto it =
        std::find_if(rig.begin(), rig.end(), [&](const CameraModel& c) { return c.name == view; });
    if (it == rig.end()) throw InitError("eval: field view '" + view + "' is not a twin camera");
    recorded_cameras_.push_back(gendp::CameraModel::make(
        view, it->intrinsic_matrix(), it->extrinsic_matrix(), it->width, it->height));
    view_index_.push_back(static_cast<int>(it - rig.begin()));
  }
  set_oracle_takeover(options_.oracle_takeover);
  set_oracle_takeover_at_step(options_.oracle_takeover_at_step);
  TaskOracle::check_grasp_mode(task_name, options_.takeover_grasp_mode,
                               "eval: takeover grasp mode");
  if (options_.video_view >= static_cast<int>(cameras_.cameras().size())) {
    throw InitError("eval: video view " + std::to_string(options_.video_view) + " out of range");
  }
  task_->reset(0);
  robot_model_ = std::make_shared<const RobotModel>(RobotModel::from_urdf_file(
      task_config.robot_urdf.empty() ? default_robot_urdf() : task_config.robot_urdf));
  base_ = to_isometry(task_->robot_base());
  robots_ = std::make_unique<RobotSet>(std::vector<ArmPlacement>{{"arm0", robot_model_, base_}});
  pipeline_ =
      std::make_unique<ObservationPipeline>(pipeline, *robots_, backbone, reference_descriptors);
  data_ = std::make_unique<PolicyData>(model);
  views_.resize(fc.views.size());
  fields_.assign(static_cast<std::size_t>(pc.n_obs_steps),
                 std::vector<float>(static_cast<std::size_t>(fc.output_channels()) *
                                    static_cast<std::size_t>(fc.num_points)));
  q_.resize(static_cast<std::size_t>(robots_->num_positions()));
}

PolicyRollout::~PolicyRollout() = default;

void PolicyRollout::set_oracle_takeover(int delay_steps) {
  if (delay_steps >= 0 && options_.oracle_takeover_at_step >= 0) {
    throw InitError("eval: a takeover after the lift and one at a fixed step exclude each other");
  }
  options_.oracle_takeover = delay_steps;
}

void PolicyRollout::set_oracle_takeover_at_step(int step) {
  if (step >= 0 && options_.oracle_takeover >= 0) {
    throw InitError("eval: a takeover after the lift and one at a fixed step exclude each other");
  }
  options_.oracle_takeover_at_step = step;
}

bool PolicyRollout::observe(int slot, PolicyEpisode& ep) {
  for (std::size_t v = 0; v < views_.size(); ++v) {
    const RenderedView& r = cameras_.latest(static_cast<std::size_t>(view_index_[v]));
    ObservationView& o = views_[v];
    o.color = {r.rgb.data(), r.height, r.width};
    o.depth = {r.depth_mm.data(), r.height, r.width};
    o.part_labels = {r.part.data(), r.height, r.width};
    o.instance_labels = {r.instance.data(), r.height, r.width};
    o.camera = &recorded_cameras_[v];
  }
  // Model positions: the 7 arm joints then the driven finger (the second is its mimic).
  const auto arm = task_->robot().arm_positions();
  const auto fingers = task_->robot().finger_positions();
  std::size_t k = 0;
  for (double x : arm)
    if (k < q_.size()) q_[k++] = x;
  for (double x : fingers)
    if (k < q_.size()) q_[k++] = x;

  auto t0 = Clock::now();
  StepStatus s = pipeline_->compute_features(views_);
  ep.times.features.push_back(ms_since(t0));
  if (s.ok()) {
    t0 = Clock::now();
    s = pipeline_->build_field(views_, q_);
    ep.times.field.push_back(ms_since(t0));
  }
  if (!s.ok()) {
    if (ep.first_error.empty())
      ep.first_error = std::string("field: ") + step_code_name(s.code) + " (" + s.detail + ")";
    return false;
  }
  const auto out = pipeline_->output();
  std::copy(out.begin(), out.end(), fields_[static_cast<std::size_t>(slot)].begin());
  return true;
}

PolicyEpisode PolicyRollout::run(std::uint64_t seed) {
  Task& task = *task_;
  task.reset(seed);
  if (!same_pose(to_isometry(task.robot_base()), base_)) {
    throw InitError("eval: the task moved the robot base between episodes");
  }
  cameras_.begin_episode(task, seed);
  const PolicyConfig& pc = model_.config();
  const int n_obs = pc.n_obs_steps, n_act = pc.n_action_steps;
  const int video_view = video_on_ ? options_.video_view : -1;

  PolicyEpisode ep;
  ep.seed = seed;
  ep.instance = task.randomization().instance;
  ep.object_xy = task.randomization().object_xy;
  ep.object_yaw = task.randomization().object_yaw;
  const Eigen::Isometry3d tcp0 = task.controller().tcp_pose();
  Action10 hold = make_action(tcp0.translation(), tcp0.linear(), task.robot().gripper_width());
  std::vector<Action10> plan(static_cast<std::size_t>(n_act));
  bool plan_ok = false;
  std::vector<bool> frame_ok(static_cast<std::size_t>(n_obs), false);
  std::vector<const float*> frames(static_cast<std::size_t>(n_obs));
  // Empty for a published policy; the twin's answer for a privileged one (diagnostics).
  const std::vector<float> privileged = privileged_state(pc.privileged, task.randomization());
  int stable = 0;
  TaskOracle oracle;
  DemoFrameRecorder demo_frames;
  const double object_z0 = task.scene().pose(task.objects().front().second).position[2];
  int lift_step = -1;
  // The oracle takes the arm (oracle_takeover) at step t: recording starts with this frame.
  // Held but not yet lifted kTakeoverRiseM (a fixed-step takeover during the grasp): the oracle
  // first lifts it to its own lift height (0.12 m).
  auto take_over = [&](int t) {
    const double rise = task.scene().pose(task.objects().front().second).position[2] - object_z0;
    oracle = TaskOracle::take_over(task, lift_step < 0 ? std::max(0.0, 0.12 - rise) : 0.0,
                                   options_.takeover_grasp_mode);
    ep.takeover_step = t;
    if (options_.record_takeover) {
      cameras_.begin_recording(ep.demo);
      demo_frames.begin(task, ep.demo);
    }
  };
  const bool takeover_on = options_.oracle_takeover >= 0;
  for (int t = 0; !task.done(); ++t) {
    const bool held = task.robot().grasp_engaged();
    if (!oracle && lift_step < 0 && held &&
        task.scene().pose(task.objects().front().second).position[2] > object_z0 + kTakeoverRiseM)
      lift_step = t;
    if (takeover_on && !oracle) {
      if (lift_step >= 0 && t == lift_step + options_.oracle_takeover && held) take_over(t);
    }
    if (!oracle && t == options_.oracle_takeover_at_step) take_over(t);
    const int r = t % n_act;
    // Once the oracle has the arm (oracle_takeover) no field is built; the cameras still render.
    const bool need_obs = !oracle && (r == 0 || n_act - r <= n_obs - 1);
    // Every step renders (the depth-noise streams advance per frame, as in the recorded
    // demonstrations), whether or not a field or a video frame reads it.
    cameras_.render(task);
    if (need_obs) {
      const int slot = t % n_obs;
      frame_ok[static_cast<std::size_t>(slot)] = observe(slot, ep);
      if (t == 0 && options_.keep_first_field && frame_ok[0]) {
        ep.first_field = fields_[0];
        for (const int idx : view_index_)
          ep.first_colors.push_back(cameras_.latest(static_cast<std::size_t>(idx)).rgb);
      }
      if (t == 0) {  // the training windows repeat the first frame
        for (int j = 1; j < n_obs; ++j) {
          fields_[static_cast<std::size_t>(j)] = fields_[0];
          frame_ok[static_cast<std::size_t>(j)] = frame_ok[0];
        }
      }
    }
    if (video_view >= 0) {
      const RenderedView& v = cameras_.latest(static_cast<std::size_t>(video_view));
      ep.video.push_back(v.rgb);
      ep.video_height = v.height;
      ep.video_width = v.width;
    }
    if (!oracle && r == 0) {
      plan_ok = true;
      for (int j = n_obs - 1; j >= 0; --j) {
        const int slot = std::max(t - j, 0) % n_obs;
        frames[static_cast<std::size_t>(n_obs - 1 - j)] =
            fields_[static_cast<std::size_t>(slot)].data();
        plan_ok = plan_ok && frame_ok[static_cast<std::size_t>(slot)];
      }
      if (plan_ok) {
        auto t0 = Clock::now();
        data_->encode(frames, executor_, privileged);
        ep.times.encoder.push_back(ms_since(t0));
        t0 = Clock::now();
        const StepStatus s = policy_sample(model_, *data_, data_->global_cond().data(),
                                           seed * 1009 + static_cast<std::uint64_t>(t), executor_);
        ep.times.denoise.push_back(ms_since(t0));
        ++ep.chunks;
        plan_ok = s.ok();
        if (!s.ok() && ep.first_error.empty())
          ep.first_error = std::string("policy: ") + step_code_name(s.code) + " (" + s.detail + ")";
        if (plan_ok) {
          const auto rows = data_->execute_decoded();
          for (int k = 0; k < n_act; ++k) {
            const ArmAction& a = rows[static_cast<std::size_t>(k)];
            // The pose as an arm command carries it (unit quaternion), as over DDS.
            const Eigen::Matrix3d rot = command_rotation(command_quaternion_xyzw(a));
            plan[static_cast<std::size_t>(k)] =
                make_action(Eigen::Vector3d(a.xyz[0], a.xyz[1], a.xyz[2]), rot, a.gripper);
          }
        }
      }
    }
    if (!oracle) {
      if (plan_ok) {
        hold = plan[static_cast<std::size_t>(r)];
      } else {
        ++ep.failed_steps;
      }
      // Before the delay is up, the takeover comes at the step the policy would let go.
      if (takeover_on && lift_step >= 0 && held && hold[9] > kTakeoverOpenM) take_over(t);
    }
    const bool recording = oracle && options_.record_takeover;
    if (oracle) hold = oracle.next();
    if (recording) {  // this step's frame, rendered above, and the state before the step
      cameras_.append_latest(ep.demo);
      demo_frames.observe(task, ep.demo);
    }
    task.step(hold);
    if (recording) demo_frames.act(task, ep.demo, hold);
    const bool ok = task.success();
    if (ok && ep.first_success_step < 0) ep.first_success_step = task.steps_taken();
    ep.trace.push_back(trace_row(task));
    stable = ok ? stable + 1 : 0;
    if (options_.stable_success_steps > 0 && stable >= options_.stable_success_steps) break;
    if (recording && oracle.finished()) break;  // a demonstration ends where the oracle's do
  }
  ep.steps = task.steps_taken();
  ep.ik_misses = task.controller().ik_misses();
  ep.success = task.success();
  ep.held_at_end = task.robot().grasp_engaged();
  if (oracle && options_.record_takeover && cameras_.recorded_frames() != ep.demo.frames) {
    throw InitError("sim::PolicyRollout: recorded frames differ from the takeover's steps");
  }
  return ep;
}

}  // namespace gendp::sim
