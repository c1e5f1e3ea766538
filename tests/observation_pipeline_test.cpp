// The perception step as the robot runs it: backbone features + FK-posed robot points +
// the semantic field, on the synthetic plane-and-box scene with the Panda URDF.
#include "core/observation_pipeline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/color_backbone.h"
#include "core/init_error.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/field_frame.h"
#include "tests/support/robot_test_assets.h"

namespace gendp {
namespace {

struct Rig {
  test::FieldScene scene;
  std::shared_ptr<const RobotModel> panda;
  std::unique_ptr<RobotSet> robots;
  std::vector<CameraModel> cams;
  std::vector<std::vector<std::uint16_t>> depth;
  std::vector<std::vector<std::uint8_t>> color;
  std::vector<ObservationView> views;
  ObservationPipelineConfig config;
  std::vector<float> refs;
  std::unique_ptr<ColorPoolBackbone> backbone;

  Rig() {
    panda = std::make_shared<const RobotModel>(RobotModel::from_urdf_file(test::panda_urdf_path()));
    ArmPlacement arm{"arm", panda, Eigen::Isometry3d::Identity()};
    arm.base.translation() = Eigen::Vector3d(0.45, 0.05, 0.03);
    robots = std::make_unique<RobotSet>(std::vector<ArmPlacement>{arm});
    config.field = test::scene_config(scene, 600, 100, 2, 8, 12, 16);
    config.gripper.num_points = 100;
    config.robot_cloud.total_points = 3000;
    for (int v = 0; v < scene.views(); ++v) {
      cams.push_back(scene.camera(v));
      depth.push_back(scene.depth(v));
      color.emplace_back(static_cast<std::size_t>(scene.width * scene.height * 3),
                         static_cast<std::uint8_t>(40 + 50 * v));
    }
    for (int v = 0; v < scene.views(); ++v) {
      ObservationView ov;
      ov.color = {color[v].data(), scene.height, scene.width};
      ov.depth = {depth[v].data(), scene.height, scene.width};
      ov.camera = &cams[v];
      views.push_back(ov);
    }
    refs = {1, 0, 0, 0.5f, 0, 0, 0, 0, 0, 1, 0, 0, 0.2f, 0, 0, 0};
    backbone =
        std::make_unique<ColorPoolBackbone>(BackboneShape{scene.height, scene.width, 12, 16, 8});
  }
};

std::vector<double> ready_q() {
  return std::vector<double>(test::kPandaReady.begin(), test::kPandaReady.end());
}

TEST(ObservationPipeline, GripperPointsAreAppendedAtTheirFkPose) {
  Rig r;
  ObservationPipeline p(r.config, *r.robots, r.backbone.get(), r.refs);
  const auto q = ready_q();
  ASSERT_TRUE(p.step(r.views, q).ok());
  const int N = 600, G = 100;
  const auto out = p.output();
  ASSERT_EQ(out.size(), static_cast<std::size_t>((3 + 2) * N));
  const auto grip = p.gripper_points();
  ASSERT_EQ(grip.n, G);
  for (int i = 0; i < G; ++i) {
    EXPECT_EQ(out[0 * N + (N - G) + i], grip.x[i]);
    EXPECT_EQ(out[1 * N + (N - G) + i], grip.y[i]);
    EXPECT_EQ(out[2 * N + (N - G) + i], grip.z[i]);
  }
  // The gripper hangs below the flange of the ready pose: TCP height ~ 0.48 m above the base.
  double mean_z = 0;
  for (int i = 0; i < G; ++i) mean_z += grip.z[i] / G;
  EXPECT_GT(mean_z, 0.3);
  EXPECT_LT(mean_z, 0.7);
  EXPECT_EQ(p.robot_cloud_points(), 3000);
  // Semantic channels are clamped cosine similarities.
  for (int i = 0; i < 2 * N; ++i) {
    EXPECT_GE(out[3 * N + i], 0.0f);
    EXPECT_LE(out[3 * N + i], 1.0f);
  }
}

TEST(ObservationPipeline, DeterministicAndAllocationFreePerStep) {
  Rig r;
  ObservationPipeline a(r.config, *r.robots, r.backbone.get(), r.refs);
  ObservationPipeline b(r.config, *r.robots, r.backbone.get(), r.refs);
  auto q = ready_q();
  ASSERT_TRUE(a.step(r.views, q).ok());
  ASSERT_TRUE(b.step(r.views, q).ok());
  ASSERT_EQ(a.output().size(), b.output().size());
  EXPECT_TRUE(std::equal(a.output().begin(), a.output().end(), b.output().begin()));
  test::AllocCounter counter;
  for (int k = 0; k < 20; ++k) {
    q[0] = 0.01 * k;  // the arm turns: different robot points every step
    ASSERT_TRUE(a.step(r.views, q).ok());
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

TEST(ObservationPipeline, BadJointsAreReportedNotUsed) {
  Rig r;
  ObservationPipeline p(r.config, *r.robots, r.backbone.get(), r.refs);
  auto q = ready_q();
  q[3] = NAN;
  EXPECT_EQ(p.step(r.views, q).code, StepCode::kNonFiniteInput);
  q.pop_back();
  EXPECT_EQ(p.step(r.views, q).code, StepCode::kBadInput);
  EXPECT_EQ(p.step(std::span(r.views).subspan(1), ready_q()).code, StepCode::kBadInput);
}

TEST(ObservationPipeline, InitErrorsNameTheProblem) {
  Rig r;
  auto message = [&](ObservationPipelineConfig c, FeatureBackbone* b) -> std::string {
    try {
      ObservationPipeline p(c, *r.robots, b, r.refs);
    } catch (const InitError& e) {
      return e.what();
    }
    return "";
  };
  ObservationPipelineConfig c = r.config;
  c.gripper.num_points = 50;
  EXPECT_NE(message(c, r.backbone.get()).find("num_gripper_points"), std::string::npos);
  EXPECT_NE(message(r.config, nullptr).find("needs a feature backbone"), std::string::npos);
  ColorPoolBackbone wrong(BackboneShape{r.scene.height, r.scene.width, 12, 16, 16});
  EXPECT_FALSE(message(r.config, &wrong).empty());
  c = r.config;
  c.gripper.links[0].link = "no_such_finger";
  EXPECT_NE(message(c, r.backbone.get()).find("no_such_finger"), std::string::npos);
}

TEST(ObservationPipeline, XyzOnlyNeedsNoBackbone) {
  Rig r;
  ObservationPipelineConfig c = r.config;
  c.field = without_semantics(c.field);
  ObservationPipeline p(c, *r.robots, nullptr, {});
  ASSERT_TRUE(p.step(r.views, ready_q()).ok());
  EXPECT_EQ(p.output().size(), static_cast<std::size_t>(3 * 600));
}

}  // namespace
}  // namespace gendp
