#pragma once
// Configuration of the 3D semantic field builder (spec §1). Every constant of the pipeline
// lives here with the GenDP authors' value as its default; the presets give the two
// simulated tasks. "Ours w/o semantics" is the same config with num_semantic = 0 (the
// output is xyz only and no feature grids are read).
#include <cstdint>
#include <string>
#include <vector>

#include "kernels/geometry.h"

namespace gendp {

struct SemanticFieldConfig {
  // View names, in the order the step receives them (spec §1: GenDP's four views).
  std::vector<std::string> views = {"left_bottom_view", "right_bottom_view", "left_top_view",
                                    "right_top_view"};
  int image_width = 320, image_height = 240;  // after the 0.5 resize (spec §1.1)
  float depth_scale = 0.001f;                 // metres per depth unit (uint16 mm, spec §1.2)
  // Workspace crop (spec §1.4; the hang-mug box by default).
  kernels::Box3 workspace{{-0.35f, -0.3f, 0.01f}, {0.35f, 0.5f, 0.5f}};
  float voxel_size = 0.002f;             // spec §1.5
  float robot_exclusion_radius = 0.01f;  // drop points closer than this to the robot cloud
  float surface_threshold = 0.005f;      // keep |fused distance| < this (spec §1.6)
  float mu = 0.02f;                      // truncation μ of the field evaluation (spec §1.8)
  int num_points = 4000;                 // N_total: object points + gripper points
  int num_gripper_points = 400;          // N_gripper, appended after the object points
  int num_semantic = 3;                  // S; 0 = "w/o semantics"
  int feature_dim = 1024;                // D of the feature grids and reference descriptors
  int grid_h = 24, grid_w = 32;          // feature grid (spec §2: H/10, W/10)
  // Static capacity for the candidates that enter the surface filter and FPS (after the
  // voxel downsample and the robot exclusion). A frame with more is down-selected
  // deterministically (an even stride over the voxel order) and counted in the stats.
  std::int64_t candidate_capacity = 131072;
  std::int64_t robot_cloud_capacity = 16384;  // most robot points per step
  // When set, a step with a missing view (null depth) returns kMissingView and writes
  // nothing; otherwise the view is left out of that step and counted.
  bool require_all_views = false;

  int num_object_points() const { return num_points - num_gripper_points; }
  int num_views() const { return static_cast<int>(views.size()); }
  int output_channels() const { return 3 + num_semantic; }

  // Throws InitError("semantic field config: <field> ...") naming the first bad field.
  void validate() const;
};

// Hang mug (spec §1.11): N 4000, gripper 400, S 3, the hang-mug workspace.
SemanticFieldConfig hang_mug_field_config();
// Insert pencil: N 1000, gripper 100, S 1, y in [-0.3, 0.3].
SemanticFieldConfig pencil_field_config();
// The same cloud with xyz only (C = 3).
SemanticFieldConfig without_semantics(SemanticFieldConfig config);

}  // namespace gendp
