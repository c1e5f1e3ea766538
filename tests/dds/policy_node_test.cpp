// The policy side over DDS with 20 % of the image samples dropped: a synthetic 4-view scene
// (tests/support/field_scene.h) is published instant by instant; the node takes only complete
// instants (the rest are skipped and counted), runs the field and a small random-weight
// policy, and keeps publishing chunks.
#include "platform/dds/policy_node.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "core/robot_model.h"
#include "platform/dds/camera_messages.h"
#include "tests/dds/dds_test_support.h"
#include "tests/dds/scene_camera_side.h"
#include "tests/support/field_frame.h"
#include "tests/support/panda_robot_set.h"
#include "tests/support/policy_test_data.h"
#include "tests/support/robot_test_assets.h"

namespace gendp::dds {
namespace {

using test::steady_seconds;

PolicyConfig tiny_policy() {
  PolicyConfig c = gendp::test::small_policy_config();
  c.encoder.in_channels = 3;  // xyz only (no semantics: no backbone needed)
  return c;
}

TEST(DdsPolicyNode, TwentyPercentDroppedImagesAreSkippedStepsAndThePolicyKeepsRunning) {
  constexpr std::uint32_t kDomain = 114;
  DdsDomain domain(kDomain, loopback_config_xml());
  DdsParticipant cameras_side(kDomain), policy_side(kDomain), arm_side(kDomain);

  // Perception + policy, as `gendp deploy` builds them (small sizes).
  ::gendp::test::FieldScene scene;
  RobotSet robots = ::gendp::test::panda_robot_set(Eigen::Vector3d(0.45, 0.05, 0.03));
  ObservationPipelineConfig pc;
  pc.field = ::gendp::test::scene_config(scene, 300, 50, 0, 8, 12, 16);
  pc.gripper.num_points = 50;
  pc.robot_cloud.total_points = 1000;
  ObservationPipeline pipeline(pc, robots, nullptr, {});
  const PolicyConfig cfg = tiny_policy();
  const std::string weights =
      (std::filesystem::temp_directory_path() / "gendp_dds_policy_node_test.safetensors").string();
  ::gendp::test::write_random_policy(cfg, weights, 11);
  const auto model = PolicyModel::load(weights, cfg);
  PolicyData data(*model);
  SerialExecutor exec;
  PolicyNodeConfig nc;
  nc.views = pc.field.views;
  nc.height = scene.height;
  nc.width = scene.width;
  nc.joint_dof = 8;
  PolicyNode node(policy_side, nc, pipeline, *model, data, exec);
  DdsReader<ActionChunkMsg> chunks(arm_side, kActionChunkTopic, action_qos());

  // The camera side.
  test::SceneCameraSide cameras(cameras_side, nc.views, scene);
  ASSERT_TRUE(cameras.wait_for_node(5.0));
  const double ready_end = steady_seconds() + 5.0;
  while (!node.cameras_ready() && steady_seconds() < ready_end) {
    node.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(node.cameras_ready());

  std::vector<double> q(::gendp::test::kPandaReady.begin(), ::gendp::test::kPandaReady.end());
  std::mt19937 rng(5);
  std::bernoulli_distribution drop(0.2);
  constexpr int kInstants = 30;
  int instants_with_drops = 0, dropped = 0;
  for (int k = 0; k < kInstants; ++k) {
    const double stamp = 0.1 * k;
    bool any = false;
    for (std::size_t v = 0; v < nc.views.size(); ++v) {
      if (drop(rng)) {
        any = true;
        ++dropped;
      } else {
        cameras.write_color(v, stamp);
      }
      if (drop(rng)) {
        any = true;
        ++dropped;
      } else {
        cameras.write_depth(v, stamp);
      }
    }
    cameras.write_joints(stamp, q);
    instants_with_drops += any;
    // The node's loop for this instant's period (it waits out the grace for incomplete ones).
    const double end = steady_seconds() + 0.1;
    while (steady_seconds() < end) {
      node.poll();
      node.step(steady_seconds());
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  // What the arm side receives are well-formed chunks (random weights: any finite pose).
  ChunkLimits anywhere;
  anywhere.workspace = {{-1e3, -1e3, -1e3}, {1e3, 1e3, 1e3}};
  anywhere.gripper_min = -1e3;
  anywhere.gripper_max = 1e3;
  int received = 0;
  chunks.take([&](const ActionChunkMsg& m, const dds_sample_info_t&) {
    received += validate_action_chunk(m, anywhere, std::nullopt).ok;
  });
  std::printf("%d of %d image samples dropped (%d instants touched): %s\n", dropped, kInstants * 8,
              instants_with_drops, node.report().c_str());
  const SyncCounts& s = node.sync_counts();
  EXPECT_EQ(s.used() + s.skipped(), kInstants);  // every instant decided once
  EXPECT_GE(s.skipped(), instants_with_drops);   // (more only if loopback itself lost one)
  EXPECT_GT(s.used(), 0);
  EXPECT_EQ(node.chunks_published(), s.used());  // every used instant publishes
  EXPECT_GE(node.policy_steps(), 1);
  EXPECT_EQ(node.errors(), 0);
  EXPECT_GT(received, 0);
  std::filesystem::remove(weights);
}

}  // namespace
}  // namespace gendp::dds
