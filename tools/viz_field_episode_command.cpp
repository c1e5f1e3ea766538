// gendp viz field-episode: the semantic field of one recorded frame, built exactly as the
// policy sees it (the task config's field, robot, backbone and references, the runtime's
// observation pipeline), as pictures (tools/support/field_picture_set.h).
#include <CLI/CLI.hpp>

#include <cstdio>

#include "core/init_error.h"
#include "core/observation_pipeline.h"
#include "platform/episode_file.h"
#include "platform/episode_observation.h"
#include "support/field_picture_set.h"
#include "support/task_config.h"

namespace gendp::tools {

namespace {

struct Args {
  std::string config, episode, out;
  std::vector<std::string> overrides;
  std::int64_t frame = 0;
  std::vector<double> eye = {0.3, -0.7, 0.7};
  int radius = 2;
};

void run(const Args& a) {
  const TaskConfig task = load_task_config(a.config, a.overrides);
  const SemanticFieldConfig& fc = task.field.pipeline.field;
  const Episode ep = read_episode(a.episode, fc.views);
  if (a.frame < 0 || a.frame >= ep.frames) {
    throw InitError("--frame " + std::to_string(a.frame) + ": '" + a.episode + "' has " +
                    std::to_string(ep.frames) + " frames");
  }
  auto model =
      std::make_shared<const RobotModel>(RobotModel::from_urdf_file(task.field.robot.urdf));
  EpisodeObservation obs(ep, fc, model, a.episode);
  obs.load_frame(a.frame);
  BackboneInstance backbone = task.make_backbone();
  ObservationPipeline pipe(task.field.pipeline, obs.robots(), backbone.backbone.get(), task.refs);
  std::vector<PictureView> pics;
  for (std::size_t v = 0; v < fc.views.size(); ++v)
    pics.push_back({fc.views[v], obs.cameras()[v], obs.views()[v].color});
  const StepStatus s = pipe.step(obs.views(), obs.joint_positions());
  if (!s.ok()) {
    throw InitError(std::string("field of frame ") + std::to_string(a.frame) + ": " +
                    step_code_name(s.code) + " (" + s.detail + ")");
  }
  write_field_pictures(a.out, pipe.output(), fc, pics, a.eye, a.radius);
  std::printf("wrote %s/field.png (virtual camera: xyz, then each of %d channels; backbone %s)\n",
              a.out.c_str(), fc.num_semantic, pipe.backbone_name());
}

}  // namespace

void register_viz_field_episode_command(CLI::App& app) {
  auto* cmd = app.get_subcommand("viz")->add_subcommand(
      "field-episode", "The semantic field of one recorded frame, as the policy sees it");
  auto a = std::make_shared<Args>();
  cmd->add_option("--config", a->config, "task config (field, robot, backbone, refs)")->required();
  cmd->add_option("--episode", a->episode, "episode file (HDF5)")->required();
  cmd->add_option("--frame", a->frame, "frame index")->capture_default_str();
  cmd->add_option("--out", a->out, "output folder")->required();
  cmd->add_option("--set", a->overrides, "config override key=value (repeatable)");
  cmd->add_option("--eye", a->eye, "virtual camera position x y z")->expected(3);
  cmd->add_option("--radius", a->radius, "splat radius in pixels");
  cmd->callback([a] { run(*a); });
}

}  // namespace gendp::tools
