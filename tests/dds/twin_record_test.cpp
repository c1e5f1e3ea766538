// `gendp record`'s recorder on loopback: a short twin episode (platform/dds/twin/twin_node.h)
// driven by a scripted policy that publishes chunks on the wire, recorded into an episode
// file that the training loader reads (train::load_episode_tensors: fields and 10-D actions
// per frame), with the commanded steps as cartesian_action.
#ifdef GENDP_DDS_TESTS_TWIN
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <filesystem>
#include <thread>

#include "core/rotation_repr.h"
#include "platform/dds/episode_recorder.h"
#include "platform/dds/twin/twin_node.h"
#include "sim_bullet/camera_rig.h"
#include "support/task_config.h"
#include "tests/dds/dds_test_support.h"
#include "tests/support/robot_test_assets.h"
#ifdef GENDP_DDS_TESTS_TRAIN
#include "train/episode_dataset.h"
#endif

namespace gendp::dds {
namespace {

using test::steady_seconds;

tools::TaskConfig pencil_config() {
  const std::string root = ::gendp::test::repo_root();
  return tools::load_task_config(root + "/configs/insert_pencil.yaml",
                                 {"robot.urdf=" + root + "/assets/robots/panda/panda.urdf",
                                  "refs=" + root + "/configs/refs/insert_pencil_twin_parts.npy"});
}

// Per instant (rt/ee_pose), a chunk from that instant: the TCP 1 cm lower per step, gripper
// 3 cm open.
void scripted_policy(const DdsParticipant& p, const std::atomic<bool>& stop) {
  DdsReader<PoseStampedMsg> ee(p, kEePoseTopic, state_qos());
  DdsWriter<ActionChunkMsg> out(p, kActionChunkTopic, action_qos());
  ActionChunkMessage msg;
  std::uint64_t seq = 0;
  while (!stop.load()) {
    ee.wait(0.01);
    ee.take([&](const PoseStampedMsg& m, const dds_sample_info_t&) {
      ActionChunk c = test::valid_chunk(++seq, to_seconds(m.header.stamp));
      for (int k = 0; k < c.horizon; ++k) {
        ArmTarget& t = c.steps[static_cast<std::size_t>(k)];
        t.position = {m.pose.position.x, m.pose.position.y, m.pose.position.z - 0.01 * (k + 1)};
        t.orientation_xyzw = {m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z,
                              m.pose.orientation.w};
        t.gripper = 0.03;
      }
      msg.set(c);
      out.write(msg.msg());
    });
  }
}

TEST(DdsRecord, ATwinEpisodeOverLoopbackIsRecordedIntoAFileTheTrainingLoaderReads) {
  constexpr std::uint32_t kDomain = 131;
  constexpr int kSteps = 5;
  const tools::TaskConfig task = pencil_config();
  const SemanticFieldConfig& fc = task.field.pipeline.field;
  DdsDomain domain(kDomain, loopback_config_xml());
  DdsParticipant twin_side(kDomain), policy_side(kDomain), recorder_side(kDomain);

  EpisodeRecorderConfig rc;
  rc.views = fc.views;
  rc.height = fc.image_height;
  rc.width = fc.image_width;
  rc.labels = true;
  rc.sim = true;
  EpisodeRecorder recorder(recorder_side, rc);

  TwinNodeConfig tc;
  tc.task = "insert_pencil";
  tc.max_steps = kSteps;
  tc.first_chunk_timeout_s = 5.0;
  tc.hold_timeout_s = 2.0;  // the scripted policy is fast; no holds from a loaded machine
  // Not the default rig: the poses the twin publishes are the rig's (twin-node --camera-rig).
  tc.camera_rig = "sideways";
  try {
    TwinNode bad(twin_side, tc);
    ADD_FAILURE() << "an unknown camera rig was accepted";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("sideways"), std::string::npos) << e.what();
  }
  tc.camera_rig = "around";
  TwinNode twin(twin_side, tc);
  std::atomic<bool> stop{false};
  std::thread policy([&] { scripted_policy(policy_side, stop); });
  ASSERT_TRUE(twin.wait_for_subscriber(10.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // every reader matched
  std::atomic<bool> twin_done{false};
  TwinEpisodeResult result;
  std::thread twin_thread([&] {
    result = twin.run_episode(3, 0);
    twin_done = true;
  });
  const double end = steady_seconds() + 60.0;
  while (recorder.current_frames() < kSteps && steady_seconds() < end) {
    recorder.wait(0.01);
    recorder.poll();
  }
  twin_thread.join();
  for (int i = 0; i < 20; ++i) {  // the last chunks
    recorder.wait(0.01);
    recorder.poll();
  }
  stop = true;
  policy.join();
  std::printf("twin: %d steps, executed %lld, held %lld; recorder: %s\n", result.steps,
              static_cast<long long>(result.executed), static_cast<long long>(result.held),
              recorder.counts().report().c_str());
  EXPECT_EQ(result.executed, kSteps);
  const Episode e = recorder.take_episode(true);
  ASSERT_EQ(e.frames, kSteps);
  EXPECT_EQ(recorder.counts().messages.rejected(), 0);

  const auto dir = std::filesystem::temp_directory_path() / "gendp_dds_record_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = episode_path(dir.string(), 0);
  write_episode(path, e);
  const Episode back = read_episode(path, fc.views);
  ASSERT_EQ(back.frames, kSteps);
  EXPECT_EQ(back.views.size(), fc.views.size());
  EXPECT_EQ(back.height, fc.image_height);
  EXPECT_EQ(back.full_joint_pos_dim, 9);
  EXPECT_EQ(back.joint_pos_dim, 8);
  EXPECT_FALSE(back.views.front().part_labels.empty());
  const auto rig = sim::make_camera_rig(sim::camera_rig_preset("around"));
  const auto front = sim::make_camera_rig(sim::camera_rig_preset("front"));
  int moved = 0;
  for (const EpisodeView& v : back.views) {
    const auto it =
        std::find_if(rig.begin(), rig.end(), [&](const auto& c) { return c.name == v.name; });
    ASSERT_NE(it, rig.end()) << v.name;
    const auto want = it->extrinsic_matrix();
    for (int k = 0; k < 16; ++k)
      EXPECT_NEAR(v.extrinsic[static_cast<std::size_t>(k)], want[k], 1e-6) << v.name;
    const auto f =
        std::find_if(front.begin(), front.end(), [&](const auto& c) { return c.name == v.name; });
    moved += std::abs(f->extrinsic_matrix()[3] - want[3]) > 1e-3 ||
             std::abs(f->extrinsic_matrix()[7] - want[7]) > 1e-3;
  }
  EXPECT_EQ(moved, 2);  // the top pair
  // cartesian_action is what was commanded: step 0 of each instant's chunk, 1 cm below the
  // TCP it was computed from (ee_pos of the same frame), gripper 3 cm.
  for (std::int64_t t = 0; t < back.frames; ++t) {
    const double* a = &back.cartesian_action[static_cast<std::size_t>(t) * 7];
    const double* o = &back.ee_pos[static_cast<std::size_t>(t) * 7];
    EXPECT_NEAR(a[0], o[0], 1e-9);
    EXPECT_NEAR(a[2], o[2] - 0.01, 1e-9) << "frame " << t;
    EXPECT_NEAR(a[6], 0.03, 1e-12);
    // The gripper width in joint_pos is the sum of the two finger positions.
    const double* fq = &back.full_joint_pos[static_cast<std::size_t>(t) * 9];
    EXPECT_NEAR(back.joint_pos[static_cast<std::size_t>(t) * 8 + 7], fq[7] + fq[8], 1e-12);
  }
  // The arm moved down between frames as commanded (the twin executed the chunks).
  EXPECT_LT(back.ee_pos[(kSteps - 1) * 7 + 2], back.ee_pos[2] - 0.01);

#ifdef GENDP_DDS_TESTS_TRAIN
  train::DatasetSpec spec;
  spec.pipeline = task.field.pipeline;
  spec.urdf_path = task.field.robot.urdf;
  spec.reference_descriptors = task.refs;
  spec.backbone_key = task.backbone_key();
  spec.make_backbone = [&task]() { return task.make_backbone().backbone_owner(); };
  train::DatasetReport report;
  const auto tensors = train::load_episode_tensors({path}, spec, false, &report);
  ASSERT_EQ(tensors.size(), 1u);
  EXPECT_EQ(report.loaded, 1);
  EXPECT_EQ(report.failed_frames, 0);
  EXPECT_EQ(report.frames, kSteps);
  EXPECT_EQ(tensors[0].fields.size(0), kSteps);
  EXPECT_EQ(tensors[0].actions.size(0), kSteps);
  EXPECT_EQ(tensors[0].actions.size(1), 10);
#endif
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gendp::dds
#endif  // GENDP_DDS_TESTS_TWIN
