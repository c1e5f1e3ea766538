// Validation of received messages, view synchronisation, the watchdog and the arm bridge:
// pure functions and classes, no DDS entities.
#include "platform/dds/message_validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "platform/dds/arm_bridge.h"
#include "platform/dds/view_sync.h"
#include "tests/dds/dds_test_support.h"

namespace gendp::dds {
namespace {

using test::valid_chunk;

TEST(DdsValidation, ValidChunkIsAcceptedAndDecodes) {
  ActionChunkMessage m;
  m.set(valid_chunk(5, 12.3));
  const Verdict v = validate_action_chunk(m.msg(), ChunkLimits{}, std::nullopt);
  EXPECT_TRUE(v.ok) << v.describe();
  EXPECT_TRUE(validate_action_chunk(m.msg(), ChunkLimits{}, 4u).ok);
  const ActionChunk c = decode_action_chunk(m.msg());
  EXPECT_EQ(c.sequence_id, 5u);
  EXPECT_EQ(c.horizon, 8);
  EXPECT_NEAR(c.execution_start, 12.3, 1e-9);
  EXPECT_NEAR(c.step_period, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(c.at(3, 0).position[0], 0.13);
  EXPECT_EQ(c.step_at(12.29), -1);
  EXPECT_EQ(c.step_at(12.3), 0);
  EXPECT_EQ(c.step_at(12.55), 2);
  EXPECT_EQ(c.step_at(13.1), -1);  // past the horizon
}

struct Case {
  const char* name;
  void (*corrupt)(ActionChunkMsg&);
  RejectReason reason;
  const char* described;
};

TEST(DdsValidation, EachCorruptionIsRejectedNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  static double s_nan, s_inf;
  s_nan = nan;
  s_inf = inf;
  const Case cases[] = {
      {"arms", [](ActionChunkMsg& m) { m.arms = 2; }, RejectReason::kWrongSize, "wrong size: arms"},
      {"horizon", [](ActionChunkMsg& m) { m.horizon = 0; }, RejectReason::kWrongSize,
       "wrong size: horizon"},
      {"steps", [](ActionChunkMsg& m) { m.steps._length = 7; }, RejectReason::kWrongSize,
       "wrong size: steps"},
      {"nan x", [](ActionChunkMsg& m) { m.steps._buffer[3].pose.position.x = s_nan; },
       RejectReason::kNonFinite, "non-finite: steps[3].pose.position"},
      {"inf q", [](ActionChunkMsg& m) { m.steps._buffer[6].pose.orientation.w = s_inf; },
       RejectReason::kNonFinite, "non-finite: steps[6].pose.orientation"},
      {"nan gripper", [](ActionChunkMsg& m) { m.steps._buffer[0].gripper = s_nan; },
       RejectReason::kNonFinite, "non-finite: steps[0].gripper"},
      {"quaternion", [](ActionChunkMsg& m) { m.steps._buffer[2].pose.orientation.x = 0.5; },
       RejectReason::kBadValue, "bad value: steps[2].pose.orientation"},
      {"workspace", [](ActionChunkMsg& m) { m.steps._buffer[5].pose.position.z = 2.0; },
       RejectReason::kOutOfWorkspace, "out of workspace: steps[5].pose.position"},
      {"gripper", [](ActionChunkMsg& m) { m.steps._buffer[1].gripper = 0.5; },
       RejectReason::kOutOfWorkspace, "out of workspace: steps[1].gripper"},
      {"stale", [](ActionChunkMsg& m) { m.sequence_id = 3; }, RejectReason::kStaleSequence,
       "stale sequence: sequence_id"},
      {"repeat", [](ActionChunkMsg& m) { m.sequence_id = 4; }, RejectReason::kStaleSequence,
       "stale sequence: sequence_id"},
      {"nanosec", [](ActionChunkMsg& m) { m.execution_start.nanosec = 1000000000u; },
       RejectReason::kBadValue, "bad value: execution_start.nanosec"},
      {"period", [](ActionChunkMsg& m) { m.step_period_ns = 0; }, RejectReason::kBadValue,
       "bad value: step_period_ns"},
  };
  for (const Case& c : cases) {
    ActionChunkMessage m;
    m.set(valid_chunk(10, 1.0));
    c.corrupt(m.msg());
    const Verdict v = validate_action_chunk(m.msg(), ChunkLimits{}, 4u);
    EXPECT_FALSE(v.ok) << c.name;
    EXPECT_EQ(v.reason, c.reason) << c.name;
    EXPECT_EQ(v.describe(), c.described) << c.name;
  }
}

// One random corruption of a valid chunk (every kind above, random positions and values).
void corrupt_randomly(ActionChunkMessage& m, std::mt19937& rng) {
  std::uniform_int_distribution<int> kind(0, 9);
  ActionChunkMsg& msg = m.msg();
  const auto n = msg.steps._length;
  const auto i = std::uniform_int_distribution<std::uint32_t>(0, n - 1)(rng);
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  const double b = bad[rng() % 3];
  switch (kind(rng)) {
    case 0:
      msg.arms = 1 + 1 + rng() % 5;
      break;
    case 1:
      msg.horizon = (rng() % 2) ? 0 : 65 + rng() % 1000;
      break;
    case 2:
      msg.steps._length = rng() % n;
      break;
    case 3:
      (&msg.steps._buffer[i].pose.position.x)[rng() % 3] = b;
      break;
    case 4:
      (&msg.steps._buffer[i].pose.orientation.x)[rng() % 4] = b;
      break;
    case 5:
      msg.steps._buffer[i].gripper = b;
      break;
    case 6:
      msg.steps._buffer[i].pose.position.x = 1.0 + std::uniform_real_distribution<>(0, 100)(rng);
      break;
    case 7:
      msg.steps._buffer[i].pose.orientation.w = 2.0;
      break;
    case 8:
      msg.sequence_id = rng() % 101;
      break;  // <= the last accepted (100)
    default:
      msg.step_period_ns = 2000000000u;
      break;
  }
}

TEST(DdsValidation, TenThousandMalformedChunksAreAllRejectedAndNoneExecuted) {
  test::FakeArm arm;
  ArmBridge bridge(arm, ArmBridgeConfig{});
  ActionChunkMessage first;
  first.set(valid_chunk(100, 0.0));
  ASSERT_TRUE(bridge.receive(first.msg(), 0.0).ok);
  ASSERT_EQ(bridge.tick(0.0, 0.0), TickAction::kExecuted);
  const std::size_t executed_before = arm.commands.size();
  std::mt19937 rng(7);
  for (int k = 0; k < 10000; ++k) {
    ActionChunkMessage m;
    ActionChunk c = valid_chunk(101 + k, 0.0);
    for (auto& s : c.steps) s.position[0] = 0.5;  // marks anything that would execute
    m.set(c);
    corrupt_randomly(m, rng);
    EXPECT_FALSE(bridge.receive(m.msg(), 0.0).ok) << k;
  }
  EXPECT_EQ(bridge.counts().rejected(), 10000);
  EXPECT_EQ(bridge.counts().accepted(), 1);
  std::int64_t sum = 0;
  for (int r = 0; r < kNumRejectReasons; ++r)
    sum += bridge.counts().count(static_cast<RejectReason>(r));
  EXPECT_EQ(sum, 10000);
  EXPECT_GT(bridge.counts().count(RejectReason::kNonFinite), 0);
  EXPECT_GT(bridge.counts().count(RejectReason::kStaleSequence), 0);
  EXPECT_NE(bridge.counts().report().find("rejected 10000"), std::string::npos);
  // Still the first chunk: its step 1 at t = 0.1, never a malformed target.
  ASSERT_EQ(bridge.tick(0.1, 0.05), TickAction::kExecuted);
  ASSERT_EQ(arm.commands.size(), executed_before + 1);
  for (const auto& t : arm.commands) EXPECT_LT(t.position[0], 0.4);
}

TEST(DdsValidation, ImageCameraInfoJointStateAndPoseChecks) {
  std::vector<std::uint8_t> px(4 * 3 * 3);
  ImageMsg im{};
  char enc[] = "rgb8";
  im.encoding = enc;
  im.height = 3;
  im.width = 4;
  im.step = 12;
  im.data._length = im.data._maximum = static_cast<std::uint32_t>(px.size());
  im.data._buffer = px.data();
  const ImageExpectation e{3, 4, "rgb8"};
  EXPECT_TRUE(validate_image(im, e).ok);
  im.step = 11;
  EXPECT_EQ(validate_image(im, e).describe(), "wrong size: step");
  im.step = 12;
  im.data._length = 35;
  EXPECT_EQ(validate_image(im, e).describe(), "wrong size: data");
  im.data._length = 36;
  im.width = 5;
  EXPECT_EQ(validate_image(im, e).describe(), "wrong size: width");
  im.width = 4;
  EXPECT_EQ(validate_image(im, ImageExpectation{3, 4, "16UC1"}).describe(), "bad value: encoding");

  CameraInfoMsg ci{};
  ci.height = 3;
  ci.width = 4;
  const double k[9] = {100, 0, 2, 0, 100, 1.5, 0, 0, 1};
  for (int i = 0; i < 9; ++i) ci.k[i] = k[i];
  ci.r[0] = ci.r[4] = ci.r[8] = 1;
  EXPECT_TRUE(validate_camera_info(ci, 3, 4).ok);
  ci.k[4] = std::nan("");
  EXPECT_EQ(validate_camera_info(ci, 3, 4).describe(), "non-finite: k[4]");
  ci.k[4] = -1;
  EXPECT_EQ(validate_camera_info(ci, 3, 4).describe(), "bad value: k[4]");

  std::vector<double> q(8, 0.1);
  JointStateMsg js{};
  js.position._length = js.position._maximum = 8;
  js.position._buffer = q.data();
  EXPECT_TRUE(validate_joint_state(js, 8).ok);
  EXPECT_EQ(validate_joint_state(js, 7).describe(), "wrong size: position");
  q[5] = INFINITY;
  EXPECT_EQ(validate_joint_state(js, 8).describe(), "non-finite: position[5]");

  PoseStampedMsg p{};
  p.pose.orientation.w = 1.0;
  EXPECT_TRUE(validate_pose(p).ok);
  p.pose.orientation.w = 0.9;
  EXPECT_EQ(validate_pose(p).describe(), "bad value: pose.orientation");
}

TEST(DdsViewSync, SkewStaleAndMissingViewsAreNotUsed) {
  const ViewSyncConfig cfg{0.02, 0.25};
  const double ok[] = {1.0, 1.0, 1.01, 1.0};
  EXPECT_EQ(check_views(ok, 1.05, cfg).result, SyncResult::kOk);
  EXPECT_DOUBLE_EQ(check_views(ok, 1.05, cfg).stamp, 1.01);
  const double skew[] = {1.0, 0.9, 1.0, 1.0};
  const SyncDecision s = check_views(skew, 1.0, cfg);
  EXPECT_EQ(s.result, SyncResult::kSkew);
  EXPECT_EQ(s.stream, 1);
  EXPECT_EQ(check_views(ok, 1.3, cfg).result, SyncResult::kStale);
  const double missing[] = {1.0, NAN, 1.0};
  EXPECT_EQ(check_views(missing, 1.0, cfg).result, SyncResult::kMissing);
  EXPECT_EQ(check_views(missing, 1.0, cfg).stream, 1);
  SyncCounts c;
  c.add(check_views(ok, 1.0, cfg));
  c.add(check_views(skew, 1.0, cfg));
  c.add(check_views(missing, 1.0, cfg));
  EXPECT_EQ(c.used(), 1);
  EXPECT_EQ(c.skipped(), 2);
  EXPECT_EQ(c.report(), "used 1, skipped 2 (missing 1, stale 0, skew 1)");
}

TEST(DdsArmBridge, HoldsWithoutAChunkAndWhenTheWatchdogExpires) {
  test::FakeArm arm;
  ArmBridge bridge(arm, ArmBridgeConfig{});
  EXPECT_EQ(bridge.tick(0.0, 0.0), TickAction::kHeld);  // nothing received yet
  ActionChunkMessage m;
  m.set(valid_chunk(1, 10.0));  // steps due from exec time 10.0 for 0.8 s
  ASSERT_TRUE(bridge.receive(m.msg(), 100.0).ok);
  EXPECT_EQ(bridge.tick(9.95, 100.0), TickAction::kHeld);  // not yet due
  // 50 Hz ticks on the wall clock; the chunk would cover 0.8 s but no new chunk arrives.
  int first_hold = -1;
  for (int i = 0; i < 40; ++i) {
    const double wall = 100.01 + 0.02 * i;
    const TickAction a = bridge.tick(10.01 + 0.02 * i, wall);
    if (a == TickAction::kHeld && first_hold < 0) first_hold = i;
  }
  EXPECT_EQ(first_hold, 10);  // 0.21 s: the first tick more than 0.2 s after the chunk
  EXPECT_EQ(bridge.watchdog_holds(), 1);
  EXPECT_NEAR(bridge.max_hold_latency_s(), 0.21, 1e-9);
  ASSERT_EQ(arm.commands.size(), 10u);
  EXPECT_DOUBLE_EQ(arm.commands[9].position[0], 0.11);  // step 1 at exec 10.19
  // A fresh chunk resumes execution; a repeat of its sequence id is rejected.
  m.set(valid_chunk(2, 11.0));
  ASSERT_TRUE(bridge.receive(m.msg(), 101.0).ok);
  EXPECT_FALSE(bridge.receive(m.msg(), 101.0).ok);
  EXPECT_EQ(bridge.tick(11.0, 101.0), TickAction::kExecuted);
}

}  // namespace
}  // namespace gendp::dds
