// The policy side over DDS with 20 % of the image samples dropped: a synthetic 4-view scene
// (tests/support/field_scene.h) is published instant by instant; the node takes only complete
// instants (the rest are skipped and counted), runs the field and a small random-weight
// policy, and keeps publishing chunks.
#include "platform/dds/policy_node.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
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

// Perception + policy, as `gendp deploy` builds them (small sizes), on the synthetic scene.
struct PolicySide {
  ::gendp::test::FieldScene scene;
  RobotSet robots = ::gendp::test::panda_robot_set(Eigen::Vector3d(0.45, 0.05, 0.03));
  ObservationPipelineConfig pc = [this] {
    ObservationPipelineConfig c;
    c.field = ::gendp::test::scene_config(scene, 300, 50, 0, 8, 12, 16);
    c.gripper.num_points = 50;
    c.robot_cloud.total_points = 1000;
    return c;
  }();
  ObservationPipeline pipeline{pc, robots, nullptr, {}};
  std::unique_ptr<const PolicyModel> model;
  std::unique_ptr<PolicyData> data;
  SerialExecutor exec;
  PolicyNodeConfig nc;
  explicit PolicySide(const std::string& name,
                      PrivilegedState privileged = PrivilegedState::kNone) {
    PolicyConfig cfg = tiny_policy();
    cfg.privileged = privileged;
    const std::string weights = (std::filesystem::temp_directory_path() / name).string();
    ::gendp::test::write_random_policy(cfg, weights, 11);
    model = PolicyModel::load(weights, cfg);
    std::filesystem::remove(weights);
    data = std::make_unique<PolicyData>(*model);
    nc.views = pc.field.views;
    nc.height = scene.height;
    nc.width = scene.width;
    nc.joint_dof = 8;
  }
  PolicyNode node(const DdsParticipant& p) { return {p, nc, pipeline, *model, *data, exec}; }
};

// A policy told the twin's state (PolicyConfig::privileged) cannot run on a robot, which does
// not observe it: deploy refuses it at init, naming the state.
TEST(DdsPolicyNode, APrivilegedPolicyIsRefusedAtInit) {
  constexpr std::uint32_t kDomain = 141;
  DdsDomain domain(kDomain, loopback_config_xml());
  DdsParticipant policy_side(kDomain);
  PolicySide side("gendp_dds_policy_node_privileged.safetensors", PrivilegedState::kObjectYaw);
  std::string msg;
  try {
    PolicyNode node = side.node(policy_side);
  } catch (const InitError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("object_yaw"), std::string::npos) << msg;
  EXPECT_NE(msg.find("deploy"), std::string::npos) << msg;
}

TEST(DdsPolicyNode, TwentyPercentDroppedImagesAreSkippedStepsAndThePolicyKeepsRunning) {
  constexpr std::uint32_t kDomain = 114;
  DdsDomain domain(kDomain, loopback_config_xml());
  DdsParticipant cameras_side(kDomain), policy_side(kDomain), arm_side(kDomain);
  PolicySide side("gendp_dds_policy_node_test.safetensors");
  const auto& scene = side.scene;
  const PolicyNodeConfig& nc = side.nc;
  PolicyNode node = side.node(policy_side);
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
}

// One node run over the given instants (stamp, joint positions) of the synthetic scene, on
// its own domain; returns the chunk published for each instant (every instant is complete).
std::vector<ActionChunk> run_node(std::uint32_t domain_id, std::uint64_t seed,
                                  const std::vector<std::pair<double, std::vector<double>>>& at) {
  DdsDomain domain(domain_id, loopback_config_xml());
  DdsParticipant cameras_side(domain_id), policy_side(domain_id), arm_side(domain_id);
  PolicySide side("gendp_dds_episode_test_" + std::to_string(domain_id));
  side.nc.seed = seed;
  const auto& scene = side.scene;
  const PolicyNodeConfig& nc = side.nc;
  PolicyNode node = side.node(policy_side);
  DdsReader<ActionChunkMsg> chunks(arm_side, kActionChunkTopic, action_qos());
  test::SceneCameraSide cameras(cameras_side, nc.views, scene);
  std::vector<ActionChunk> out;
  if (!cameras.wait_for_node(5.0)) return out;
  const double ready_end = steady_seconds() + 5.0;
  while (!node.cameras_ready() && steady_seconds() < ready_end) {
    node.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (auto [stamp, q] : at) {
    for (std::size_t v = 0; v < nc.views.size(); ++v) {
      cameras.write_color(v, stamp);
      cameras.write_depth(v, stamp);
    }
    cameras.write_joints(stamp, q);
    const std::int64_t before = node.chunks_published();
    const double end = steady_seconds() + 5.0;
    while (node.chunks_published() == before && steady_seconds() < end) {
      node.poll();
      node.step(steady_seconds());
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    std::optional<ActionChunk> got;
    const double take_end = steady_seconds() + 2.0;
    while (!got && steady_seconds() < take_end) {
      chunks.wait(0.01);
      chunks.take(
          [&](const ActionChunkMsg& m, const dds_sample_info_t&) { got = decode_action_chunk(m); });
    }
    if (!got) return out;
    out.push_back(*got);
  }
  return out;
}

// Episodes: a jump of the instants starts a new one. Its chunks must be those of a fresh node
// started on that episode with the next seed: no frame or plan row of the last episode is
// used, the step index restarts, and the noise follows (seed + episode) * 1009 + step.
TEST(DdsPolicyNode, AJumpOfTheInstantsStartsAFreshEpisodeWithTheNextSeed) {
  std::vector<double> q1(::gendp::test::kPandaReady.begin(), ::gendp::test::kPandaReady.end());
  std::vector<double> q2 = q1;
  q2[0] += 0.3;  // the second episode starts elsewhere: the last frame of the first differs
  std::vector<std::pair<double, std::vector<double>>> both, second;
  for (int k = 0; k < 5; ++k) both.push_back({0.1 * k, q1});  // ends mid-plan (8 rows)
  for (int k = 0; k < 10; ++k) {
    both.push_back({1000.0 + 0.1 * k, q2});
    second.push_back({1000.0 + 0.1 * k, q2});
  }
  const std::vector<ActionChunk> a = run_node(115, 40, both);
  const std::vector<ActionChunk> b = run_node(116, 41, second);
  ASSERT_EQ(a.size(), both.size());
  ASSERT_EQ(b.size(), second.size());
  for (std::size_t k = 0; k < b.size(); ++k) {
    const ActionChunk& x = a[5 + k];
    const ActionChunk& y = b[k];
    ASSERT_EQ(x.horizon, y.horizon) << "instant " << k;
    ASSERT_EQ(x.steps.size(), y.steps.size());
    for (std::size_t i = 0; i < x.steps.size(); ++i) {
      EXPECT_EQ(x.steps[i].position, y.steps[i].position) << "instant " << k << " row " << i;
      EXPECT_EQ(x.steps[i].orientation_xyzw, y.steps[i].orientation_xyzw);
    }
  }
  // The noise seed matters, so the equality above is not automatic: the same episode with
  // the first episode's seed samples other chunks.
  const std::vector<ActionChunk> c = run_node(117, 40, second);
  ASSERT_FALSE(c.empty());
  EXPECT_NE(c[0].steps[0].position, b[0].steps[0].position);
  // Without the reset the second episode would start with 3 rows left of the first's plan.
  EXPECT_EQ(a[5].horizon, a[0].horizon);
}

}  // namespace
}  // namespace gendp::dds
