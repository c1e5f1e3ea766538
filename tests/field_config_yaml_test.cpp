#include "platform/field_config_yaml.h"

#include <gtest/gtest.h>

namespace gendp {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_field_config(YAML::Load(text), "t.yaml");
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

TEST(FieldConfigYaml, PresetsAndOverrides) {
  auto a = parse_field_config(YAML::Load("field: {preset: pencil}"), "t.yaml");
  EXPECT_EQ(a.pipeline.field.num_points, 1000);
  EXPECT_EQ(a.pipeline.field.num_gripper_points, 100);
  EXPECT_EQ(a.pipeline.gripper.num_points, 100);
  EXPECT_EQ(a.pipeline.field.num_semantic, 1);
  auto b = parse_field_config(
      YAML::Load("field: {preset: hang_mug, feature_dim: 384, semantics: false, "
                 "workspace_min: [-0.3, -0.3, 0.0]}\nrobot: {cloud_total_points: 5000}"),
      "t.yaml");
  EXPECT_EQ(b.pipeline.field.num_points, 4000);
  EXPECT_EQ(b.pipeline.field.num_semantic, 0);
  EXPECT_EQ(b.pipeline.field.feature_dim, 384);
  EXPECT_FLOAT_EQ(b.pipeline.field.workspace.min[0], -0.3f);
  EXPECT_EQ(b.pipeline.robot_cloud.total_points, 5000);
  EXPECT_NE(describe_field_config(a.pipeline), describe_field_config(b.pipeline));
  EXPECT_EQ(describe_field_config(a.pipeline), describe_field_config(a.pipeline));
}

TEST(FieldConfigYaml, ErrorsNameFileAndKey) {
  EXPECT_NE(error_of("field: {preset: cup}").find("t.yaml: field.preset"), std::string::npos);
  EXPECT_NE(error_of("field: {voxel_sise: 0.002}").find("field.voxel_sise: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of("field: {voxel_size: two}").find("field.voxel_size: expected a number"),
            std::string::npos);
  EXPECT_NE(error_of("field: {grid: [24]}").find("field.grid"), std::string::npos);
  EXPECT_NE(error_of("field: {num_points: 100, num_gripper_points: 400}").find("t.yaml"),
            std::string::npos);
  EXPECT_NE(error_of("robot: {arms: 0}").find("robot.arms"), std::string::npos);
  EXPECT_NE(error_of("robot: {gripper_links: {panda_hand: x}}").find("gripper_links.panda_hand"),
            std::string::npos);
  EXPECT_NE(error_of("field: [1, 2]").find("field: expected a section"), std::string::npos);
}

}  // namespace
}  // namespace gendp
