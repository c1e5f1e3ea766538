#pragma once
// The `field:` and `robot:` sections of a task config, into the observation pipeline's
// config (core/observation_pipeline.h):
//
//   field:
//     preset: hang_mug          # hang_mug | pencil: the spec's values; keys below override
//     semantics: true           # false = "Ours w/o semantics" (num_semantic = 0)
//     num_points: 4000          # N_total (object + gripper points)
//     num_gripper_points: 400
//     num_semantic: 3           # S
//     feature_dim: 384          # D of the backbone
//     grid: [24, 32]            # feature grid h, w
//     image_size: [240, 320]    # H, W of the views after the resize
//     views: [left_bottom_view, right_bottom_view, left_top_view, right_top_view]
//     workspace_min: [-0.35, -0.3, 0.01]
//     workspace_max: [0.35, 0.5, 0.5]
//     voxel_size: 0.002
//     robot_exclusion_radius: 0.01
//     surface_threshold: 0.005
//     mu: 0.02
//     candidate_capacity: 131072
//     require_all_views: false
//   robot:
//     urdf: assets/robots/panda/panda.urdf
//     gripper_links: {panda_leftfinger: 0.2, panda_rightfinger: 0.2, panda_hand: 0.6}
//     gripper_seed: 0
//     cloud_points_per_m2: 20000
//     cloud_total_points: 0     # > 0: exactly this many robot points
//     cloud_seed: 1
//     arms: 1
//
// Unknown keys and ill-typed values are InitErrors naming the file and key; the result is
// validated (InitError naming the field).
#include <string>

#include "core/observation_pipeline.h"
#include "platform/yaml_fields.h"

namespace gendp {

struct RobotSelection {
  std::string urdf = "assets/robots/panda/panda.urdf";
  int arms = 1;
};

struct FieldSelection {
  ObservationPipelineConfig pipeline;
  RobotSelection robot;
};

FieldSelection parse_field_config(const YAML::Node& root, const std::string& source);

// A canonical text of everything that changes a field's values (the training cache key).
std::string describe_field_config(const ObservationPipelineConfig& c);

}  // namespace gendp
