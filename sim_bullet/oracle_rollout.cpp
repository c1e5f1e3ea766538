#include "sim_bullet/oracle_rollout.h"

#include "sim_bullet/object_catalog.h"

#include <cmath>
#include <cstdio>

#include "core/init_error.h"
#include "core/mesh_file.h"
#include "core/robot_model.h"
#include "sim_bullet/demo_frame_recorder.h"
#include "sim_bullet/demo_provenance.h"
#include "sim_bullet/oracle_hang_mug.h"
#include "sim_bullet/oracle_insert_pencil.h"
#include "sim_bullet/render_jitter.h"
#include "sim_bullet/task_hang_mug.h"
#include "sim_bullet/task_insert_pencil.h"
#include "sim_bullet/task_oracle.h"
#include "sim_bullet/view_recorder.h"

namespace gendp::sim {

OracleRollout::OracleRollout(const std::string& task_name, const TaskConfig& config,
                             const RolloutOptions& options)
    : name_(task_name),
      options_(options),
      task_(make_task(task_name, config)),
      cameras_(config.robot_urdf.empty() ? default_robot_urdf() : config.robot_urdf,
               options.cameras, options.raster) {
  TaskOracle::check_grasp_mode(name_, options_.grasp_mode, "grasp mode");
}

int OracleRollout::num_grasp_modes() const {
  return TaskOracle::num_grasp_modes(name_);
}

OracleRollout::~OracleRollout() = default;

RolloutResult OracleRollout::run(std::uint64_t seed) {
  Task& task = *task_;
  task.reset(seed);
  RolloutResult result;
  result.instance = task.randomization().instance;
  result.grasp_mode = options_.grasp_mode >= 0
                          ? options_.grasp_mode
                          : static_cast<int>(seed % static_cast<std::uint64_t>(num_grasp_modes()));
  TaskOracle oracle = TaskOracle::start(task, result.grasp_mode);

  Episode& e = result.episode;
  if (options_.record_images) {
    cameras_.begin_episode(task, seed);
    cameras_.begin_recording(e);
  }
  DemoFrameRecorder frames;
  frames.begin(task, e);
  ActionNoise noise(options_.action_noise, seed);
  while (!task.done() && !oracle.finished()) {
    // Observation.
    if (options_.record_images) cameras_.record(task, e);
    frames.observe(task, e);
    // Action.
    const Action10 a = oracle.next();
    result.phases.push_back(oracle.phase_name());
    if (options_.action_noise.enabled()) {
      task.step(noise.perturb(a, oracle.noise_scale()));
      result.noise_offset_m.push_back(noise.last_offset().norm());
    } else {
      task.step(a);
      result.noise_offset_m.push_back(0.0);
    }
    result.trace.push_back(trace_row(task));
    frames.act(task, e, a);
  }
  result.steps = task.steps_taken();
  double noise_sq = 0.0;
  for (double d : result.noise_offset_m) noise_sq += d * d;
  if (e.frames > 0) result.noise_rms_m = std::sqrt(noise_sq / e.frames);
  result.success = task.success();
  std::string how = "oracle grasp mode " + std::to_string(result.grasp_mode);
  if (options_.action_noise.enabled()) {
    char noise_text[96];
    std::snprintf(noise_text, sizeof noise_text, "; DART action noise sd %.4f m, correlation %.3f",
                  options_.action_noise.position_sigma_m, options_.action_noise.correlation);
    how += noise_text;
  }
  e.provenance = demo_provenance(name_, task.config(), seed, how, options_.cameras.name);
  if (options_.record_images && cameras_.recorded_frames() != e.frames) {
    throw InitError("sim::OracleRollout: recorded frames differ from steps");
  }
  return result;
}

}  // namespace gendp::sim
