#include "core/observation_pipeline.h"

#include <string>

#include "core/init_error.h"

namespace gendp {

void ObservationPipelineConfig::validate(int num_arms) const {
  field.validate();
  gripper.validate();
  robot_cloud.validate();
  if (field.num_gripper_points != gripper.num_points * num_arms) {
    throw InitError("observation config: field.num_gripper_points = " +
                    std::to_string(field.num_gripper_points) + " but gripper.num_points x arms = " +
                    std::to_string(gripper.num_points) + " x " + std::to_string(num_arms));
  }
}

namespace {

const RobotModel& first_model(const RobotSet& set) {
  return set.model(0);
}

void check_same_model(const RobotSet& set) {
  for (int a = 1; a < set.num_arms(); ++a) {
    if (&set.model(a) != &set.model(0)) {
      throw InitError("observation pipeline: arm '" + set.arm(a).name +
                      "' uses a different robot model; all arms must share one");
    }
  }
}

SemanticFieldConfig with_cloud_capacity(SemanticFieldConfig c, std::int64_t points) {
  if (c.robot_cloud_capacity < points) c.robot_cloud_capacity = points;
  return c;
}

}  // namespace

ArenaPlan ObservationPipeline::make_plan(const SemanticFieldConfig& f, std::int64_t gripper_points,
                                         std::int64_t cloud_points, Handles* h,
                                         std::size_t* grid_floats) {
  ArenaPlan plan;
  *grid_floats =
      f.num_semantic > 0 ? static_cast<std::size_t>(f.grid_h) * f.grid_w * f.feature_dim : 0;
  h->features = plan.persistent_array<float>(
      "view feature grids", std::max<std::size_t>(1, *grid_floats * f.num_views()));
  const auto ng = static_cast<std::size_t>(gripper_points);
  const auto nc = static_cast<std::size_t>(cloud_points);
  h->grip_x = plan.persistent_array<float>("gripper x", ng);
  h->grip_y = plan.persistent_array<float>("gripper y", ng);
  h->grip_z = plan.persistent_array<float>("gripper z", ng);
  h->cloud_x = plan.persistent_array<float>("robot cloud x", nc);
  h->cloud_y = plan.persistent_array<float>("robot cloud y", nc);
  h->cloud_z = plan.persistent_array<float>("robot cloud z", nc);
  plan.freeze();
  return plan;
}

ObservationPipeline::ObservationPipeline(const ObservationPipelineConfig& config,
                                         const RobotSet& robots, FeatureBackbone* backbone,
                                         std::span<const float> reference_descriptors)
    : config_(config),
      robots_(robots),
      backbone_(backbone),
      gripper_((config.validate(robots.num_arms()), check_same_model(robots),
                RobotSurfacePoints::sample_gripper(first_model(robots), config.gripper))),
      cloud_(RobotSurfacePoints::sample_robot_cloud(first_model(robots), config.robot_cloud)),
      fk_(robots),
      plan_(make_plan(config.field, gripper_.size() * robots.num_arms(),
                      cloud_.size() * robots.num_arms(), &h_, &grid_floats_)),
      arena_(plan_) {
  config_.field = with_cloud_capacity(config_.field, cloud_.size() * robots.num_arms());
  const SemanticFieldConfig& f = config_.field;
  if (f.num_semantic > 0) {
    if (backbone_ == nullptr) {
      throw InitError("observation pipeline: num_semantic = " + std::to_string(f.num_semantic) +
                      " needs a feature backbone");
    }
  }
  field_ = std::make_unique<SemanticField>(f, reference_descriptors);
  if (f.num_semantic > 0) field_->check_backbone(*backbone_);
  features_ = arena_.view<float>(h_.features).data();
  auto span_of = [&](BufferHandle x, BufferHandle y, BufferHandle z) {
    auto vx = arena_.view<float>(x), vy = arena_.view<float>(y), vz = arena_.view<float>(z);
    return kernels::PointsSpan{vx.data(), vy.data(), vz.data(),
                               static_cast<std::int64_t>(vx.size())};
  };
  grip_ = span_of(h_.grip_x, h_.grip_y, h_.grip_z);
  cloud_pts_ = span_of(h_.cloud_x, h_.cloud_y, h_.cloud_z);
  frames_.resize(static_cast<std::size_t>(f.num_views()));
}

kernels::PointsView ObservationPipeline::gripper_points() const {
  return grip_;
}
kernels::PointsView ObservationPipeline::robot_cloud() const {
  return cloud_pts_;
}

StepStatus ObservationPipeline::compute_features(std::span<const ObservationView> views) {
  const SemanticFieldConfig& f = config_.field;
  if (static_cast<int>(views.size()) != f.num_views()) {
    return {StepCode::kBadInput, "observation: number of views differs from the config"};
  }
  if (f.num_semantic == 0) return StepStatus::success();
  for (int v = 0; v < f.num_views(); ++v) {
    const ObservationView& view = views[v];
    if (view.depth.mm == nullptr || view.color.rgb == nullptr) continue;  // missing view
    BackboneInput in;
    in.color = view.color;
    in.part_labels = view.part_labels;
    in.instance_labels = view.instance_labels;
    in.view_index = v;
    FeatureGridSpan out{features_ + grid_floats_ * v, f.grid_h, f.grid_w, f.feature_dim};
    const StepStatus s = backbone_->compute(in, out);
    if (!s.ok()) return s;
  }
  return StepStatus::success();
}

StepStatus ObservationPipeline::build_field(std::span<const ObservationView> views,
                                            std::span<const double> q) {
  const SemanticFieldConfig& f = config_.field;
  if (static_cast<int>(views.size()) != f.num_views()) {
    return {StepCode::kBadInput, "observation: number of views differs from the config"};
  }
  if (static_cast<int>(q.size()) != robots_.num_positions()) {
    return {StepCode::kBadInput, "observation: joint position count differs from the robot"};
  }
  StepStatus s = forward_kinematics(robots_, q, fk_);
  if (!s.ok()) return s;
  if (!(s = gripper_.to_world(fk_, grip_)).ok()) return s;
  if (!(s = cloud_.to_world(fk_, cloud_pts_)).ok()) return s;
  for (int v = 0; v < f.num_views(); ++v) {
    FieldViewFrame& fr = frames_[v];
    fr.color = views[v].color;
    fr.depth = views[v].depth;
    fr.depth_metres = nullptr;
    fr.camera = views[v].camera;
    fr.features = f.num_semantic > 0 ? FeatureGridView{features_ + grid_floats_ * v, f.grid_h,
                                                       f.grid_w, f.feature_dim}
                                     : FeatureGridView{};
    if (fr.present() && fr.camera == nullptr) {
      return {StepCode::kBadInput, "observation: a present view has no camera model"};
    }
  }
  FieldFrame frame;
  frame.views = frames_;
  frame.robot_cloud = cloud_pts_;
  frame.gripper_points = grip_;
  return field_->step(frame);
}

StepStatus ObservationPipeline::step(std::span<const ObservationView> views,
                                     std::span<const double> q) {
  StepStatus s = compute_features(views);
  if (!s.ok()) return s;
  return build_field(views, q);
}

}  // namespace gendp
