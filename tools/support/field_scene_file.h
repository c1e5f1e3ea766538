#pragma once
// The small scene file the `gendp viz` commands read: V recorded views (colour PNG, 16-bit
// depth PNG in mm, 3x3 intrinsic, 4x4 world-in-camera extrinsic), the task preset and,
// optionally, reference descriptors (.npy, (S, D)), the robot cloud and gripper points
// (.npy, (M, 3) / (G, 3)). Paths are relative to the scene file.
//
//   task: hang_mug            # or pencil: the field preset (N, N_gripper, workspace)
//   feature_dim: 64           # D of the colour-pool test backbone
//   resize_ratio: 1.0         # spec §1.1: nearest-neighbour resize, intrinsics scaled
//   reference_descriptors: refs.npy
//   gripper_points: gripper.npy
//   robot_cloud: robot.npy
//   views:
//     - name: left_bottom_view
//       color: left_bottom_view_color.png
//       depth: left_bottom_view_depth.png
//       intrinsic: [[300, 0, 159.5], [0, 300, 119.5], [0, 0, 1]]
//       extrinsic: [[...], [...], [...], [0, 0, 0, 1]]
#include <string>
#include <vector>

#include "core/camera_model.h"
#include "core/reference_descriptors.h"
#include "core/semantic_field_config.h"

namespace gendp::tools {

struct SceneView {
  std::string name;
  std::vector<std::uint8_t> rgb;
  std::vector<std::uint16_t> depth;
  int height = 0, width = 0;
  CameraModel camera;
};

struct FieldSceneFile {
  std::vector<SceneView> views;
  SemanticFieldConfig config;  // preset + views + image size + S from the descriptors
  ReferenceDescriptors refs;   // empty when the file names none (S = 0)
  std::vector<float> gripper_x, gripper_y, gripper_z;
  std::vector<float> robot_x, robot_y, robot_z;
};

// Throws InitError / std::runtime_error naming the file and key.
FieldSceneFile load_field_scene(const std::string& path);

// Writes a synthetic scene (table + box seen by GenDP's four views at 240 x 320, colour by
// surface) with reference descriptors clicked on the box top, a box side and the table
// through the colour-pool backbone, and a gripper cluster. Returns the scene file path.
std::string write_demo_scene(const std::string& dir, int feature_dim);

}  // namespace gendp::tools
