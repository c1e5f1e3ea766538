// Task configs (tools/support/task_config.h): the policy's pose points must read the field's
// gripper block, and a mismatch is an InitError naming both keys and the file.
#include "support/task_config.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/init_error.h"
#include "tests/support/robot_test_assets.h"

namespace gendp::tools {
namespace {

TaskConfig hang_mug(std::vector<std::string> set) {
  set.push_back("robot.urdf=" + test::panda_urdf_path());
  set.push_back("refs=" + test::repo_root() + "/configs/refs/hang_mug_twin_parts.npy");
  return load_task_config(test::repo_root() + "/configs/hang_mug.yaml", set);
}

TEST(TaskConfig, PosePointsReadTheFieldsGripperPoints) {
  // The bundled Hang Mug recipe: pose points of the 400-point gripper block, object centres,
  // part centroids at floor 0.4 and the body -> handle direction (configs/hang_mug.yaml).
  const TaskConfig t = hang_mug({});
  EXPECT_EQ(t.policy.encoder.gripper_points, 400);
  EXPECT_EQ(t.policy.encoder.pose_points, 8);
  EXPECT_TRUE(t.policy.encoder.object_centres);
  EXPECT_TRUE(t.policy.encoder.part_centroids);
  EXPECT_FLOAT_EQ(t.policy.encoder.part_centroid_floor, 0.4f);
  EXPECT_EQ(t.policy.encoder.part_direction_from, 1);  // body
  EXPECT_EQ(t.policy.encoder.part_direction_to, 0);    // handle
  EXPECT_EQ(t.policy.encoder.feature_dim(), t.policy.encoder.out_dim + 8 * 3 + 3 * 4 + 2);
  EXPECT_EQ(t.policy.encoder.pose_point_index(0), 4000 - 400 + 25);
  const TaskConfig published =
      hang_mug({"policy.encoder.gripper_points=0", "policy.encoder.pose_points=0",
                "policy.encoder.object_centres=false", "policy.encoder.part_centroids=false",
                "policy.encoder.part_direction_from=-1", "policy.encoder.part_direction_to=-1"});
  EXPECT_EQ(published.policy.encoder.feature_dim(), published.policy.encoder.out_dim);
  try {
    hang_mug({"policy.encoder.gripper_points=100", "policy.encoder.pose_points=8"});
    FAIL() << "pose points outside the gripper block were accepted";
  } catch (const InitError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("hang_mug.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("policy.encoder.gripper_points = 100"), std::string::npos) << m;
    EXPECT_NE(m.find("field.num_gripper_points = 400"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace gendp::tools
