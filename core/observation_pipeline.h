#pragma once
// One control step's perception, from what the robot measures to what the policy reads:
// V RGB-D views + joint positions -> backbone features per view -> robot cloud and gripper
// points at the current FK -> the semantic field builder -> (3 + S) x N field.
// The same object runs on the robot, in twin evaluation and in training's field
// precompute, so a policy always sees fields made one way.
//
// Static: the constructor samples the robot's surface points, sizes every buffer (one
// arena: per-view feature grids, posed gripper and robot points) and builds the field
// builder (its own arena). step() allocates nothing and returns a StepStatus.
#include <memory>
#include <span>
#include <vector>

#include "core/arena.h"
#include "core/arena_plan.h"
#include "core/camera_model.h"
#include "core/feature_backbone.h"
#include "core/robot_model.h"
#include "core/robot_surface_points.h"
#include "core/semantic_field.h"
#include "core/semantic_field_config.h"

namespace gendp {

struct ObservationPipelineConfig {
  SemanticFieldConfig field;
  GripperSamplingConfig gripper;  // per arm; field.num_gripper_points = arms x num_points
  RobotCloudConfig robot_cloud;
  // Throws InitError naming the field (including the gripper count mismatch).
  void validate(int num_arms) const;
};

// One view of one instant.
struct ObservationView {
  ColorImageView color;
  DepthImageView depth;                         // null mm = the view is missing this step
  LabelImageView part_labels, instance_labels;  // the twin only (the simulated backbone)
  const CameraModel* camera = nullptr;
};

class ObservationPipeline {
 public:
  // backbone may be null when field.num_semantic == 0; otherwise its shape must match the
  // field config (InitError). reference_descriptors: S x D. robots must outlive this.
  ObservationPipeline(const ObservationPipelineConfig& config, const RobotSet& robots,
                      FeatureBackbone* backbone, std::span<const float> reference_descriptors);

  ObservationPipeline(const ObservationPipeline&) = delete;
  ObservationPipeline& operator=(const ObservationPipeline&) = delete;

  // views in config.field.views order; q = robots.num_positions() joint positions.
  StepStatus step(std::span<const ObservationView> views, std::span<const double> q);
  // Features only (the backbone part), for callers that time stages separately.
  StepStatus compute_features(std::span<const ObservationView> views);
  // The field from the last compute_features() and q.
  StepStatus build_field(std::span<const ObservationView> views, std::span<const double> q);

  std::span<const float> output() const { return field_->output(); }
  const SemanticField& field() const { return *field_; }
  SemanticField& field() { return *field_; }
  const ObservationPipelineConfig& config() const { return config_; }
  std::int64_t robot_cloud_points() const { return cloud_.size() * robots_.num_arms(); }
  // Posed points of the last step (pictures, tests).
  kernels::PointsView gripper_points() const;
  kernels::PointsView robot_cloud() const;
  const char* backbone_name() const { return backbone_ ? backbone_->name() : "none (xyz only)"; }
  std::size_t arena_bytes() const { return arena_.used_bytes() + field_->arena_bytes(); }

 private:
  ObservationPipelineConfig config_;
  const RobotSet& robots_;
  FeatureBackbone* backbone_;
  RobotSurfacePoints gripper_, cloud_;
  RobotSetData fk_;
  struct Handles {
    BufferHandle features, grip_x, grip_y, grip_z, cloud_x, cloud_y, cloud_z;
  };
  static ArenaPlan make_plan(const SemanticFieldConfig& f, std::int64_t gripper_points,
                             std::int64_t cloud_points, Handles* h, std::size_t* grid_floats);

  Handles h_;
  std::size_t grid_floats_ = 0;
  ArenaPlan plan_;
  Arena arena_;
  std::unique_ptr<SemanticField> field_;
  std::vector<FieldViewFrame> frames_;  // sized at init, rewritten per step
  float* features_ = nullptr;
  kernels::PointsSpan grip_, cloud_pts_;
};

}  // namespace gendp
