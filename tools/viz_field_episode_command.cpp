// gendp viz field-episode: the semantic field of one recorded frame, built exactly as the
// policy sees it (the task config's field, robot, backbone and references, the runtime's
// observation pipeline), as pictures (tools/support/field_picture_set.h).
#include <CLI/CLI.hpp>

#include <cstdio>

#include "core/init_error.h"
#include "core/observation_pipeline.h"
#include "platform/episode_file.h"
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
  std::vector<ArmPlacement> arms;
  for (int arm = 0; arm < ep.arms; ++arm) {
    ArmPlacement p{"arm" + std::to_string(arm), model, Eigen::Isometry3d::Identity()};
    const double* m = &ep.robot_base_pose_in_world[(a.frame * ep.arms + arm) * 16];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) p.base.matrix()(r, c) = m[r * 4 + c];
    arms.push_back(p);
  }
  const RobotSet robots(arms);
  BackboneInstance backbone = task.make_backbone();
  ObservationPipeline pipe(task.field.pipeline, robots, backbone.backbone.get(), task.refs);
  const std::size_t pix = static_cast<std::size_t>(ep.height) * ep.width;
  std::vector<CameraModel> cams;
  std::vector<ObservationView> views;
  std::vector<PictureView> pics;
  cams.reserve(fc.views.size());
  for (const std::string& name : fc.views) {
    const EpisodeView& v = *ep.view(name);
    Matrix3Rows k;
    Matrix4Rows x;
    std::copy_n(&v.intrinsic[a.frame * 9], 9, k.begin());
    std::copy_n(&v.extrinsic[a.frame * 16], 16, x.begin());
    cams.push_back(CameraModel::make(name, k, x, ep.width, ep.height));
    ObservationView ov;
    ov.color = {&v.color[a.frame * pix * 3], ep.height, ep.width};
    ov.depth = {&v.depth[a.frame * pix], ep.height, ep.width};
    if (!v.part_labels.empty())
      ov.part_labels = {&v.part_labels[a.frame * pix], ep.height, ep.width};
    if (!v.instance_labels.empty())
      ov.instance_labels = {&v.instance_labels[a.frame * pix], ep.height, ep.width};
    ov.camera = &cams.back();
    views.push_back(ov);
    pics.push_back({name, cams.back(), ov.color});
  }
  const int per_arm = robots.num_positions() / ep.arms, block = ep.full_joint_pos_dim / ep.arms;
  std::vector<double> q(static_cast<std::size_t>(robots.num_positions()));
  for (int arm = 0; arm < ep.arms; ++arm)
    std::copy_n(&ep.full_joint_pos[a.frame * ep.full_joint_pos_dim + arm * block], per_arm,
                &q[static_cast<std::size_t>(arm) * per_arm]);
  const StepStatus s = pipe.step(views, q);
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
