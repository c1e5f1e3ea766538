// Glue: the semantic field fed by the robot model (Panda URDF): FK -> gripper points and the
// dense robot cloud in world frame -> exclusion and appended gripper points, per step without
// allocation.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "core/robot_model.h"
#include "core/robot_surface_points.h"
#include "core/semantic_field.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/field_bench_scene.h"
#include "tests/support/robot_test_assets.h"

namespace gendp {
namespace {

TEST(SemanticFieldRobot, PandaCloudIsExcludedAndGripperPointsAppended) {
  const RobotModel panda = RobotModel::from_urdf_file(test::panda_urdf_path());
  const RobotSurfacePoints gripper =
      RobotSurfacePoints::sample_gripper(panda, GripperSamplingConfig{});
  RobotCloudConfig cloud_config;
  cloud_config.total_points = 8000;
  const RobotSurfacePoints cloud = RobotSurfacePoints::sample_robot_cloud(panda, cloud_config);
  RobotData data(panda);
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(0.25, -0.25, 0.03);  // standing on the table
  std::vector<double> q(test::kPandaReady.begin(), test::kPandaReady.end());

  const test::FieldScene scene = test::bench_scene();
  const int dim = 16;
  SemanticFieldConfig config = test::bench_config(scene, 4000, 400, 3, dim);
  config.robot_cloud_capacity = cloud.size();
  ASSERT_EQ(gripper.size(), config.num_gripper_points);
  test::SceneFrame frame(scene, 24, 32, dim, test::random_labels(dim, 5));
  test::make_bench_frame(scene, config, 3, &frame);
  frame.robot = test::Cloud(static_cast<std::size_t>(cloud.size()));
  frame.gripper = test::Cloud(static_cast<std::size_t>(gripper.size()));
  const auto labels = test::random_labels(dim, 5);
  std::vector<float> refs;
  for (int s = 0; s < 3; ++s) refs.insert(refs.end(), labels[s].begin(), labels[s].end());
  SemanticField field(config, refs);
  const FieldFrame ff = frame.frame();

  const auto step = [&](double wiggle) {
    q[0] = wiggle;
    if (!forward_kinematics(panda, base, q, data).ok()) return false;
    if (!cloud.to_world(data, frame.robot.span()).ok()) return false;
    if (!gripper.to_world(data, frame.gripper.span()).ok()) return false;
    return field.step(ff).ok();
  };
  ASSERT_TRUE(step(0.0));
  EXPECT_LT(field.stats().after_robot, field.stats().voxels);  // the base foot removes table points
  const auto out = field.output();
  const int n = config.num_points, k = config.num_object_points();
  for (int i = 0; i < config.num_gripper_points; ++i) {
    EXPECT_EQ(out[k + i], frame.gripper.x[i]);
    EXPECT_EQ(out[2 * n + k + i], frame.gripper.z[i]);
  }
  for (int i = 0; i < k; i += 3) {
    float best = 1e9f;
    for (std::size_t j = 0; j < frame.robot.x.size(); ++j) {
      const float dx = out[i] - frame.robot.x[j], dy = out[n + i] - frame.robot.y[j],
                  dz = out[2 * n + i] - frame.robot.z[j];
      best = std::min(best, dx * dx + dy * dy + dz * dz);
    }
    ASSERT_GE(best, 0.01f * 0.01f) << "object point " << i << " is within 1 cm of the robot";
  }
  test::AllocCounter allocs;
  for (int s = 0; s < 10; ++s) ASSERT_TRUE(step(0.02 * s));
  EXPECT_EQ(allocs.allocations(), 0u);
}

}  // namespace
}  // namespace gendp
