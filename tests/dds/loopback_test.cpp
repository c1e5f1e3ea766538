// DDS on loopback: every message type round-trips with its ROS 2 type name; 10 000 malformed
// chunks through the arm node are all rejected, none executed; killing the policy side
// (deleting its participant) makes the arm hold within the 200 ms watchdog (+ one tick).
// Each test has its own domain id so tests never see each other's traffic.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <memory>
#include <random>
#include <thread>

#include "platform/dds/arm_bridge.h"
#include "platform/dds/camera_messages.h"
#include "platform/dds/dds_participant.h"
#include "platform/dds/dds_topic.h"
#include "platform/dds/dds_types.h"
#include "tests/dds/dds_test_support.h"

namespace gendp::dds {
namespace {

using test::steady_seconds;
using test::valid_chunk;

template <typename T, typename Fn>
int receive_one(const DdsReader<T>& r, Fn&& fn, double timeout_s = 5.0) {
  const double end = steady_seconds() + timeout_s;
  int got = 0;
  while (got == 0 && steady_seconds() < end) {
    r.wait(0.05);
    got = r.take(fn);
  }
  return got;
}

TEST(DdsLoopback, EveryMessageTypeRoundTrips) {
  DdsDomain domain(111, loopback_config_xml());
  DdsParticipant pub(111), sub(111);
  const std::string view = "left_top_view";
  DdsWriter<ImageMsg> wi(pub, image_topic(view, ImageStream::kDepth), image_qos());
  DdsReader<ImageMsg> ri(sub, image_topic(view, ImageStream::kDepth), image_qos());
  DdsWriter<CameraInfoMsg> wc(pub, camera_info_topic(view), camera_info_qos());
  DdsReader<CameraInfoMsg> rc(sub, camera_info_topic(view), camera_info_qos());
  DdsWriter<PoseStampedMsg> wp(pub, camera_pose_topic(view), camera_info_qos());
  DdsReader<PoseStampedMsg> rp(sub, camera_pose_topic(view), camera_info_qos());
  DdsWriter<JointStateMsg> wj(pub, kJointStatesTopic, state_qos());
  DdsReader<JointStateMsg> rj(sub, kJointStatesTopic, state_qos());
  DdsWriter<ActionChunkMsg> wa(pub, kActionChunkTopic, action_qos());
  DdsReader<ActionChunkMsg> ra(sub, kActionChunkTopic, action_qos());
  ASSERT_TRUE(wi.wait_for_readers(1, 5.0));
  ASSERT_TRUE(wa.wait_for_readers(1, 5.0));
  ASSERT_TRUE(wj.wait_for_readers(1, 5.0));
  EXPECT_STREQ(TopicType<ImageMsg>::descriptor()->m_typename, "sensor_msgs::msg::dds_::Image_");
  EXPECT_STREQ(TopicType<ActionChunkMsg>::descriptor()->m_typename,
               "gendp_msgs::msg::dds_::ActionChunk_");

  // Depth image 240 x 320 16UC1.
  std::vector<std::uint16_t> depth(240 * 320);
  for (std::size_t i = 0; i < depth.size(); ++i) depth[i] = static_cast<std::uint16_t>(i * 7);
  ImageMsg im{};
  char enc[] = "16UC1", frame[] = "cam";
  im.header.stamp = to_time_msg(3.25);
  im.header.frame_id = frame;
  im.height = 240;
  im.width = 320;
  im.encoding = enc;
  im.step = 640;
  im.data._length = im.data._maximum = static_cast<std::uint32_t>(depth.size() * 2);
  im.data._buffer = reinterpret_cast<std::uint8_t*>(depth.data());
  // Camera info and pose: retained for late joiners (transient local), so written before.
  CameraInfoMessage info;
  const Matrix3Rows k = {200, 0, 159.5, 0, 201, 119.5, 0, 0, 1};
  info.set(k, 240, 320, 3.25);
  ASSERT_GE(wc.write(info.msg()), 0);
  const Matrix4Rows w2c = {0, -1, 0, 0.1, 0, 0, -1, 0.2, 1, 0, 0, 0.8, 0, 0, 0, 1};
  char world[] = "world";
  ASSERT_GE(wp.write(camera_pose_message(w2c, 3.25, world)), 0);
  // Best-effort images: write until one arrives.
  int got = 0;
  for (int attempt = 0; attempt < 50 && got == 0; ++attempt) {
    ASSERT_GE(wi.write(im), 0);
    got = receive_one(
        ri,
        [&](const ImageMsg& m, const dds_sample_info_t&) {
          EXPECT_TRUE(validate_image(m, {240, 320, "16UC1"}).ok);
          EXPECT_EQ(0, std::memcmp(m.data._buffer, depth.data(), depth.size() * 2));
          EXPECT_DOUBLE_EQ(to_seconds(m.header.stamp), 3.25);
          EXPECT_STREQ(m.header.frame_id, "cam");
        },
        0.1);
  }
  EXPECT_EQ(got, 1);
  EXPECT_EQ(receive_one(rc,
                        [&](const CameraInfoMsg& m, const dds_sample_info_t&) {
                          EXPECT_TRUE(validate_camera_info(m, 240, 320).ok);
                          EXPECT_EQ(intrinsic_from(m), k);
                          EXPECT_STREQ(m.distortion_model, "plumb_bob");
                        }),
            1);
  EXPECT_EQ(receive_one(rp,
                        [&](const PoseStampedMsg& m, const dds_sample_info_t&) {
                          const Matrix4Rows back = world_in_camera_from(m);
                          for (int i = 0; i < 16; ++i) EXPECT_NEAR(back[i], w2c[i], 1e-12) << i;
                        }),
            1);

  std::vector<double> q = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.04};
  JointStateMsg js{};
  js.position._length = js.position._maximum = 8;
  js.position._buffer = q.data();
  got = 0;
  for (int attempt = 0; attempt < 50 && got == 0; ++attempt) {
    ASSERT_GE(wj.write(js), 0);
    got = receive_one(
        rj,
        [&](const JointStateMsg& m, const dds_sample_info_t&) {
          ASSERT_EQ(m.position._length, 8u);
          EXPECT_EQ(std::vector<double>(m.position._buffer, m.position._buffer + 8), q);
        },
        0.1);
  }
  EXPECT_EQ(got, 1);

  ActionChunkMessage chunk;
  chunk.set(valid_chunk(42, 7.5));
  ASSERT_GE(wa.write(chunk.msg()), 0);
  EXPECT_EQ(receive_one(ra,
                        [&](const ActionChunkMsg& m, const dds_sample_info_t&) {
                          EXPECT_TRUE(validate_action_chunk(m, ChunkLimits{}, std::nullopt).ok);
                          const ActionChunk c = decode_action_chunk(m);
                          EXPECT_EQ(c.sequence_id, 42u);
                          EXPECT_EQ(c.horizon, 8);
                          EXPECT_DOUBLE_EQ(c.execution_start, 7.5);
                          EXPECT_DOUBLE_EQ(c.at(7, 0).position[0], 0.17);
                        }),
            1);
}

TEST(DdsLoopback, TenThousandMalformedChunksOverDdsAreRejectedNoneExecuted) {
  DdsDomain domain(112, loopback_config_xml());
  DdsParticipant policy_side(112), arm_side(112);
  StreamQos all = action_qos();
  all.depth = 10001;  // the test counts every message: keep them all
  test::FakeArm arm;
  ArmBridgeNode node(arm_side, arm, ArmBridgeConfig{}, all);
  DdsWriter<ActionChunkMsg> w(policy_side, kActionChunkTopic, all);
  ASSERT_TRUE(w.wait_for_readers(1, 5.0));
  std::mt19937 rng(3);
  const double nan = std::nan("");
  for (int k = 0; k < 10000; ++k) {
    ActionChunkMessage m;
    m.set(valid_chunk(1 + k, 0.0));
    ArmStepMsg& s = m.msg().steps._buffer[rng() % 8];
    switch (k % 5) {
      case 0:
        s.pose.position.y = nan;
        break;
      case 1:
        s.pose.position.z = 5.0;
        break;
      case 2:
        m.msg().steps._length = 3;
        break;
      case 3:
        s.pose.orientation.w = 0.2;
        break;
      default:
        s.gripper = -1.0;
        break;
    }
    ASSERT_GE(w.write(m.msg()), 0);
    if (k % 500 == 499) node.poll(steady_seconds());
  }
  const double end = steady_seconds() + 20.0;
  while (node.bridge().counts().rejected() < 10000 && steady_seconds() < end) {
    node.wait(0.05);
    node.poll(steady_seconds());
  }
  const double now = steady_seconds();
  EXPECT_EQ(node.bridge().tick(0.0, now), TickAction::kHeld);
  EXPECT_EQ(node.bridge().counts().rejected(), 10000) << node.bridge().counts().report();
  EXPECT_EQ(node.bridge().counts().accepted(), 0);
  EXPECT_EQ(node.bridge().counts().count(RejectReason::kNonFinite), 2000);
  EXPECT_EQ(node.bridge().counts().count(RejectReason::kOutOfWorkspace), 4000);
  EXPECT_EQ(node.bridge().counts().count(RejectReason::kWrongSize), 2000);
  EXPECT_EQ(node.bridge().counts().count(RejectReason::kBadValue), 2000);
  EXPECT_TRUE(arm.commands.empty());
  std::printf("arm node after 10000 malformed chunks: %s\n",
              node.bridge().counts().report().c_str());
}

TEST(DdsLoopback, KillingThePolicySideMakesTheArmHoldWithinTheWatchdog) {
  DdsDomain domain(113, loopback_config_xml());
  DdsParticipant arm_side(113);
  test::FakeArm arm;
  ArmBridgeNode node(arm_side, arm, ArmBridgeConfig{});
  // The policy side: its own participant, publishing a fresh 8-step chunk every 100 ms (each
  // would keep the arm busy for 0.8 s without the watchdog).
  auto policy = std::make_unique<DdsParticipant>(113);
  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    DdsWriter<ActionChunkMsg> w(*policy, kActionChunkTopic, action_qos());
    w.wait_for_readers(1, 5.0);
    std::uint64_t seq = 0;
    ActionChunkMessage m;
    while (!stop) {
      m.set(valid_chunk(++seq, steady_seconds()));
      w.write(m.msg());
      for (int i = 0; i < 10 && !stop; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  // The arm's 50 Hz loop; the policy side is killed after 1 s.
  const double t0 = steady_seconds();
  double killed_at = 0.0, last_tick = t0, max_gap = 0.0;
  bool killed = false;
  while (steady_seconds() - t0 < 2.0) {
    const double now = steady_seconds();
    if (killed) max_gap = std::max(max_gap, now - last_tick);  // the ticks after the kill
    last_tick = now;
    node.poll(now);
    node.bridge().tick(now, now);
    if (!killed && now - t0 > 1.0) {
      stop = true;
      publisher.join();
      policy.reset();  // the policy process is gone: its participant and writer with it
      killed = true;
      killed_at = steady_seconds();
      last_tick = killed_at;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(killed);
  EXPECT_GT(node.bridge().executed_ticks(), 20);  // it ran while the policy was alive
  EXPECT_EQ(node.bridge().watchdog_holds(), 1);
  // Held at the first tick past the 200 ms timeout: within 0.2 s + one tick of the last chunk
  // (the tick gap measured, not assumed: the machine may be loaded).
  EXPECT_LE(node.bridge().max_hold_latency_s(), 0.2 + max_gap + 1e-6);
  EXPECT_GT(node.bridge().max_hold_latency_s(), 0.2);
  // And it keeps holding afterwards (no stale step of the last chunk is executed).
  EXPECT_EQ(node.bridge().tick(steady_seconds(), steady_seconds()), TickAction::kHeld);
  EXPECT_LT(node.bridge().watchdog().last_valid(), killed_at);
  std::printf("hold latency %.1f ms (watchdog 200 ms, largest tick gap %.1f ms)\n",
              1e3 * node.bridge().max_hold_latency_s(), 1e3 * max_gap);
}

}  // namespace
}  // namespace gendp::dds
