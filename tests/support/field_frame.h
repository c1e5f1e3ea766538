#pragma once
// A complete semantic-field input frame made from a FieldScene: cameras, depth images,
// painted feature grids, a robot cloud and gripper points, owning its storage.
#include <string>
#include <vector>

#include "core/semantic_field.h"
#include "tests/support/field_scene.h"
#include "tests/support/test_data.h"

namespace gendp::test {

struct SceneFrame {
  SceneFrame(const FieldScene& scene, int gh, int gw, int dim,
             const std::vector<std::vector<float>>& label_features)
      : robot(0), gripper(0) {
    for (int v = 0; v < scene.views(); ++v) {
      cams.push_back(scene.camera(v));
      depth.push_back(scene.depth(v));
      if (dim > 0) grids.push_back(scene.features(v, gh, gw, dim, label_features));
    }
    this->gh = gh;
    this->gw = gw;
    this->dim = dim;
    width = scene.width;
    height = scene.height;
  }

  // Views pointing at the owned storage (rebuilt on every call, so edits stay visible).
  FieldFrame frame() {
    views.clear();
    for (std::size_t v = 0; v < cams.size(); ++v) {
      FieldViewFrame f;
      f.depth = DepthImageView{depth[v].empty() ? nullptr : depth[v].data(), height, width};
      f.camera = &cams[v];
      if (dim > 0) f.features = FeatureGridView{grids[v].data(), gh, gw, dim};
      views.push_back(f);
    }
    return FieldFrame{views, robot.view(), gripper.view()};
  }

  std::vector<CameraModel> cams;
  std::vector<std::vector<std::uint16_t>> depth;
  std::vector<std::vector<float>> grids;
  std::vector<FieldViewFrame> views;
  Cloud robot, gripper;
  int gh = 0, gw = 0, dim = 0, width = 0, height = 0;
};

inline SemanticFieldConfig scene_config(const FieldScene& scene, int n, int g, int s, int dim,
                                        int gh, int gw) {
  SemanticFieldConfig c;
  c.views.clear();
  for (int v = 0; v < scene.views(); ++v) c.views.push_back("view" + std::to_string(v));
  c.image_width = scene.width;
  c.image_height = scene.height;
  c.num_points = n;
  c.num_gripper_points = g;
  c.num_semantic = s;
  c.feature_dim = dim;
  c.grid_h = gh;
  c.grid_w = gw;
  c.candidate_capacity = 100000;
  c.robot_cloud_capacity = 4096;
  return c;
}

}  // namespace gendp::test
