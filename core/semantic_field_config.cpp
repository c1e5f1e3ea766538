#include "core/semantic_field_config.h"

#include <cmath>
#include <set>

#include "core/init_error.h"

namespace gendp {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw InitError("semantic field config: " + field + " " + what);
}

void positive_finite(const char* field, float v) {
  if (!(v > 0.0f) || !std::isfinite(v)) fail(field, "= " + std::to_string(v) + " must be > 0");
}

}  // namespace

void SemanticFieldConfig::validate() const {
  if (views.empty()) fail("views", "must name at least one view");
  std::set<std::string> seen;
  for (const std::string& v : views) {
    if (v.empty()) fail("views", "has an empty name");
    if (!seen.insert(v).second) fail("views", "names '" + v + "' twice");
  }
  if (image_width <= 0 || image_height <= 0) {
    fail("image_width/image_height",
         std::to_string(image_width) + "x" + std::to_string(image_height) + " must be positive");
  }
  if (static_cast<std::int64_t>(image_width) * image_height * num_views() >= (1LL << 31)) {
    fail("image_width/image_height", "give more than 2^31 pixels over all views");
  }
  positive_finite("depth_scale", depth_scale);
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(workspace.min[a]) || !std::isfinite(workspace.max[a]) ||
        !(workspace.min[a] < workspace.max[a])) {
      fail("workspace", "axis " + std::to_string(a) + " must have finite min < max");
    }
  }
  positive_finite("voxel_size", voxel_size);
  double cells = 1;
  for (int a = 0; a < 3; ++a) {
    cells *= std::floor((workspace.max[a] - workspace.min[a]) / voxel_size) + 1;
  }
  if (cells > 4294967295.0) fail("voxel_size", "makes more than 2^32 voxels in the workspace");
  if (!(robot_exclusion_radius >= 0.0f) || !std::isfinite(robot_exclusion_radius)) {
    fail("robot_exclusion_radius", "must be finite and >= 0");
  }
  positive_finite("surface_threshold", surface_threshold);
  positive_finite("mu", mu);
  if (num_points <= 0) fail("num_points", "= " + std::to_string(num_points) + " must be > 0");
  if (num_gripper_points < 0 || num_gripper_points >= num_points) {
    fail("num_gripper_points", "= " + std::to_string(num_gripper_points) +
                                   " must be in [0, num_points = " + std::to_string(num_points) +
                                   ")");
  }
  if (num_semantic < 0) fail("num_semantic", "must be >= 0");
  if (num_semantic > 0) {
    if (feature_dim <= 0) fail("feature_dim", "must be > 0 when num_semantic > 0");
    if (grid_h <= 0 || grid_w <= 0) fail("grid_h/grid_w", "must be positive");
  }
  if (candidate_capacity < num_object_points() || candidate_capacity >= (1LL << 24)) {
    fail("candidate_capacity", "= " + std::to_string(candidate_capacity) +
                                   " must be in [num_points - num_gripper_points, 2^24)");
  }
  if (robot_cloud_capacity < 0 || robot_cloud_capacity >= (1LL << 24)) {
    fail("robot_cloud_capacity", "must be in [0, 2^24)");
  }
}

SemanticFieldConfig hang_mug_field_config() {
  return SemanticFieldConfig{};
}

SemanticFieldConfig pencil_field_config() {
  SemanticFieldConfig c;
  c.workspace = kernels::Box3{{-0.35f, -0.3f, 0.01f}, {0.35f, 0.3f, 0.5f}};
  c.num_points = 1000;
  c.num_gripper_points = 100;
  c.num_semantic = 1;
  return c;
}

SemanticFieldConfig without_semantics(SemanticFieldConfig config) {
  config.num_semantic = 0;
  return config;
}

}  // namespace gendp
