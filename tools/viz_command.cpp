// gendp viz: pictures of the views and of the semantic field built from them.
//   gendp viz demo-scene --out DIR     a synthetic table + box scene file to try the others on
//   gendp viz views --scene FILE --out DIR
//   gendp viz field --scene FILE --out DIR [--eye x,y,z] [--radius 2]
//   gendp viz field-episode --config configs/hang_mug.yaml --episode F --frame K --out DIR
//   gendp viz episode --file F --view V --out X.mp4        (tools/sim/viz_episode_command.cpp)
// `field` uses the colour-pool test backbone (core/color_backbone.h) on scene files;
// `field-episode` the task config's backbone (tools/viz_field_episode_command.cpp).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/color_backbone.h"
#include "core/npy.h"
#include "core/semantic_field.h"
#include "platform/field_pictures.h"
#include "support/field_picture_set.h"
#include "support/field_scene_file.h"

namespace gendp::tools {
namespace {

std::string join(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / name).string();
}

void run_views(const std::string& scene_path, const std::string& out) {
  const FieldSceneFile s = load_field_scene(scene_path);
  std::filesystem::create_directories(out);
  std::vector<cv::Mat> tiles;
  for (const SceneView& v : s.views)
    tiles.push_back(color_picture({v.rgb.data(), v.height, v.width}));
  for (const SceneView& v : s.views)
    tiles.push_back(depth_picture({v.depth.data(), v.height, v.width}));
  const std::string path = join(out, "views.png");
  write_png(path, tile_pictures(tiles, static_cast<int>(s.views.size())));
  std::printf("wrote %s (colour row, depth row; %zu views)\n", path.c_str(), s.views.size());
}

void run_field(const std::string& scene_path, const std::string& out, std::vector<double> eye,
               int radius) {
  FieldSceneFile s = load_field_scene(scene_path);
  std::filesystem::create_directories(out);
  const SemanticFieldConfig& c = s.config;
  SemanticField field(c, s.refs.data);
  ColorPoolBackbone backbone(default_backbone_shape(c.image_height, c.image_width, c.feature_dim));
  field.check_backbone(backbone);
  const std::size_t cell = static_cast<std::size_t>(c.grid_h) * c.grid_w * c.feature_dim;
  std::vector<std::vector<float>> grids(s.views.size(), std::vector<float>(cell));
  std::vector<FieldViewFrame> views(s.views.size());
  for (std::size_t v = 0; v < s.views.size(); ++v) {
    const SceneView& sv = s.views[v];
    BackboneInput in;
    in.color = {sv.rgb.data(), sv.height, sv.width};
    in.view_index = static_cast<int>(v);
    const StepStatus st =
        backbone.compute(in, {grids[v].data(), c.grid_h, c.grid_w, c.feature_dim});
    if (!st.ok()) throw std::runtime_error(std::string("backbone: ") + st.detail);
    views[v].color = in.color;
    views[v].depth = {sv.depth.data(), sv.height, sv.width};
    views[v].camera = &sv.camera;
    views[v].features = {grids[v].data(), c.grid_h, c.grid_w, c.feature_dim};
  }
  const kernels::PointsView robot{s.robot_x.data(), s.robot_y.data(), s.robot_z.data(),
                                  static_cast<std::int64_t>(s.robot_x.size())};
  const kernels::PointsView gripper{s.gripper_x.data(), s.gripper_y.data(), s.gripper_z.data(),
                                    static_cast<std::int64_t>(s.gripper_x.size())};
  const StepStatus st = field.step(FieldFrame{views, robot, gripper});
  if (!st.ok()) {
    throw std::runtime_error(std::string("semantic field: ") + step_code_name(st.code) + " (" +
                             st.detail + ")");
  }
  std::vector<PictureView> pics;
  for (const SceneView& v : s.views)
    pics.push_back({v.name, v.camera, {v.rgb.data(), v.height, v.width}});
  write_field_pictures(out, field.output(), c, pics, eye, radius);
  const std::int64_t n = c.num_points;
  const SemanticFieldStats& stt = field.stats();
  std::printf(
      "semantic field (backbone '%s'): %lld back-projected, %lld voxels, %lld after robot, "
      "%lld candidates, %lld surface -> %lld x %d\nwrote %s/field.png (virtual camera: xyz, then "
      "each channel), field_<view>_*.png, field.npy\n",
      backbone.name(), static_cast<long long>(stt.backprojected),
      static_cast<long long>(stt.voxels), static_cast<long long>(stt.after_robot),
      static_cast<long long>(stt.candidates), static_cast<long long>(stt.surface),
      static_cast<long long>(n), c.output_channels(), out.c_str());
}

}  // namespace

void register_viz_command(CLI::App& app) {
  auto* viz = app.add_subcommand("viz", "Pictures of recorded views and semantic fields");
  viz->require_subcommand(1);

  auto* demo = viz->add_subcommand("demo-scene", "Write a synthetic table + box scene file");
  static std::string demo_out;
  static int demo_dim = 64;
  demo->add_option("--out", demo_out, "output folder")->required();
  demo->add_option("--feature-dim", demo_dim, "D of the colour-pool backbone");
  demo->callback([] { std::printf("wrote %s\n", write_demo_scene(demo_out, demo_dim).c_str()); });

  auto* views = viz->add_subcommand("views", "Colour and depth images side by side (views.png)");
  static std::string views_scene, views_out;
  views->add_option("--scene", views_scene, "scene file (YAML)")->required();
  views->add_option("--out", views_out, "output folder")->required();
  views->callback([] { run_views(views_scene, views_out); });

  auto* field = viz->add_subcommand("field", "Build the semantic field and splat it into views");
  static std::string field_scene, field_out;
  static std::vector<double> eye = {0.0, -0.75, 0.75};
  static int radius = 2;
  field->add_option("--scene", field_scene, "scene file (YAML)")->required();
  field->add_option("--out", field_out, "output folder")->required();
  field->add_option("--eye", eye, "virtual camera position x y z (looks at the workspace)")
      ->expected(3);
  field->add_option("--radius", radius, "splat radius in pixels");
  field->callback([] { run_field(field_scene, field_out, eye, radius); });
}

}  // namespace gendp::tools
