#include "platform/field_config_yaml.h"

#include <cstdio>
#include <sstream>

namespace gendp {

FieldSelection parse_field_config(const YAML::Node& root, const std::string& source) {
  FieldSelection out;
  const YamlSection f(root["field"], source, "field");
  f.allow_only({"preset", "semantics", "num_points", "num_gripper_points", "num_semantic",
                "feature_dim", "grid", "image_size", "views", "workspace_min", "workspace_max",
                "voxel_size", "robot_exclusion_radius", "surface_threshold", "mu",
                "candidate_capacity", "require_all_views"});
  std::string preset = "hang_mug";
  f.get("preset", preset);
  SemanticFieldConfig c;
  if (preset == "hang_mug") {
    c = hang_mug_field_config();
  } else if (preset == "pencil") {
    c = pencil_field_config();
  } else {
    f.fail("preset", "expected hang_mug or pencil, got '" + preset + "'");
  }
  f.get("num_points", c.num_points);
  f.get("num_gripper_points", c.num_gripper_points);
  f.get("num_semantic", c.num_semantic);
  bool semantics = true;
  f.get("semantics", semantics);
  if (!semantics) c = without_semantics(c);
  f.get("feature_dim", c.feature_dim);
  std::vector<int> grid{c.grid_h, c.grid_w}, image{c.image_height, c.image_width};
  f.get("grid", grid);
  f.get("image_size", image);
  if (grid.size() != 2) f.fail("grid", "expected [h, w]");
  if (image.size() != 2) f.fail("image_size", "expected [H, W]");
  c.grid_h = grid[0], c.grid_w = grid[1];
  c.image_height = image[0], c.image_width = image[1];
  f.get("views", c.views);
  std::array<float, 3> lo{c.workspace.min[0], c.workspace.min[1], c.workspace.min[2]};
  std::array<float, 3> hi{c.workspace.max[0], c.workspace.max[1], c.workspace.max[2]};
  f.get("workspace_min", lo);
  f.get("workspace_max", hi);
  for (int a = 0; a < 3; ++a) c.workspace.min[a] = lo[a], c.workspace.max[a] = hi[a];
  f.get("voxel_size", c.voxel_size);
  f.get("robot_exclusion_radius", c.robot_exclusion_radius);
  f.get("surface_threshold", c.surface_threshold);
  f.get("mu", c.mu);
  f.get("candidate_capacity", c.candidate_capacity);
  f.get("require_all_views", c.require_all_views);
  out.pipeline.field = c;

  const YamlSection r(root["robot"], source, "robot");
  r.allow_only({"urdf", "gripper_links", "gripper_seed", "cloud_points_per_m2",
                "cloud_total_points", "cloud_seed", "arms"});
  r.get("urdf", out.robot.urdf);
  r.get("arms", out.robot.arms);
  if (out.robot.arms < 1) r.fail("arms", "must be >= 1");
  if (r.has("gripper_links")) {
    const YAML::Node links = r.node()["gripper_links"];
    if (!links.IsMap() || links.size() == 0) {
      r.fail("gripper_links", "expected a map link name -> fraction");
    }
    out.pipeline.gripper.links.clear();
    for (const auto& kv : links) {
      LinkShare s;
      s.link = kv.first.Scalar();
      try {
        s.fraction = kv.second.as<double>();
      } catch (const YAML::Exception&) {
        r.fail("gripper_links." + s.link, "expected a number");
      }
      out.pipeline.gripper.links.push_back(s);
    }
  }
  r.get("gripper_seed", out.pipeline.gripper.seed);
  r.get("cloud_points_per_m2", out.pipeline.robot_cloud.points_per_m2);
  r.get("cloud_total_points", out.pipeline.robot_cloud.total_points);
  r.get("cloud_seed", out.pipeline.robot_cloud.seed);
  if (c.num_gripper_points % out.robot.arms != 0) {
    f.fail("num_gripper_points",
           "must be a multiple of robot.arms = " + std::to_string(out.robot.arms));
  }
  out.pipeline.gripper.num_points = c.num_gripper_points / out.robot.arms;
  try {
    out.pipeline.validate(out.robot.arms);
  } catch (const InitError& e) {
    throw InitError(source + ": " + e.what());
  }
  return out;
}

std::string describe_field_config(const ObservationPipelineConfig& p) {
  const SemanticFieldConfig& c = p.field;
  std::ostringstream o;
  char buf[64];
  auto num = [&](const char* k, double v) {
    std::snprintf(buf, sizeof buf, "%.9g", v);
    o << k << '=' << buf << ';';
  };
  o << "views=";
  for (const auto& v : c.views) o << v << ',';
  o << ';';
  num("W", c.image_width);
  num("H", c.image_height);
  num("depth_scale", c.depth_scale);
  for (int a = 0; a < 3; ++a) num("ws_min", c.workspace.min[a]), num("ws_max", c.workspace.max[a]);
  num("voxel", c.voxel_size);
  num("robot_r", c.robot_exclusion_radius);
  num("surface", c.surface_threshold);
  num("mu", c.mu);
  num("N", c.num_points);
  num("G", c.num_gripper_points);
  num("S", c.num_semantic);
  num("D", c.feature_dim);
  num("gh", c.grid_h);
  num("gw", c.grid_w);
  num("cap", static_cast<double>(c.candidate_capacity));
  num("all_views", c.require_all_views);
  for (const auto& l : p.gripper.links) o << "grip:" << l.link << '=' << l.fraction << ';';
  num("grip_seed", static_cast<double>(p.gripper.seed));
  num("cloud_density", p.robot_cloud.points_per_m2);
  num("cloud_total", static_cast<double>(p.robot_cloud.total_points));
  num("cloud_seed", static_cast<double>(p.robot_cloud.seed));
  return o.str();
}

}  // namespace gendp
