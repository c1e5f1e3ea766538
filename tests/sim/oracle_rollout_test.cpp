#include "sim_bullet/oracle_rollout.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/init_error.h"
#include "core/rotation_repr.h"
#include "platform/episode_file.h"
#include "sim_bullet/demo_provenance.h"
#include "sim_bullet/twin_revision.h"

namespace gendp::sim {
namespace {

template <typename T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

bool same_episode(const Episode& a, const Episode& b) {
  if (a.frames != b.frames || a.views.size() != b.views.size()) return false;
  for (const EpisodeView& va : a.views) {  // by name: a reader may list views in any order
    const EpisodeView* vb = b.view(va.name);
    if (!vb || !same_bits(va.color, vb->color) || !same_bits(va.depth, vb->depth) ||
        !same_bits(va.intrinsic, vb->intrinsic) || !same_bits(va.extrinsic, vb->extrinsic)) {
      return false;
    }
  }
  return same_bits(a.cartesian_action, b.cartesian_action) &&
         same_bits(a.joint_action, b.joint_action) && same_bits(a.joint_pos, b.joint_pos) &&
         same_bits(a.full_joint_pos, b.full_joint_pos) && same_bits(a.joint_vel, b.joint_vel) &&
         same_bits(a.ee_pos, b.ee_pos) && same_bits(a.ee_vel, b.ee_vel) &&
         same_bits(a.robot_base_pose_in_world, b.robot_base_pose_in_world);
}

TEST(OracleRollout, SameSeedGivesBitIdenticalEpisodeData) {
  TaskConfig cfg;
  cfg.max_steps = 6;  // a few rendered frames keep the test short
  OracleRollout a("hang_mug", cfg), b("hang_mug", cfg);
  const RolloutResult r1 = a.run(5), r2 = b.run(5), r3 = a.run(6), r4 = a.run(5);
  ASSERT_EQ(r1.episode.frames, 6);
  r1.episode.validate("rollout");
  EXPECT_EQ(r1.episode.views.size(), 4u);
  EXPECT_TRUE(same_episode(r1.episode, r2.episode));
  EXPECT_TRUE(same_episode(r1.episode, r4.episode));  // the same object re-run
  EXPECT_FALSE(same_episode(r1.episode, r3.episode));
  EXPECT_FALSE(r1.success);  // 6 steps cannot hang a mug
  // The recorded base pose is the task's; ee_pos z of the first frame is the home TCP height.
  EXPECT_NEAR(r1.episode.robot_base_pose_in_world[3], -0.5, 1e-12);
  EXPECT_NEAR(r1.episode.ee_pos[2], 0.487, 5e-3);
  // Something of the scene is in view: every view has depth readings.
  for (const auto& v : r1.episode.views) {
    std::size_t hits = 0;
    for (auto d : v.depth) hits += d > 0;
    EXPECT_GT(hits, v.depth.size() / 4) << v.name;
  }
}

// Twin revision 3's demonstrations carry the aligning pads by default and say nothing of them;
// demonstrations made with the rule turned off (TaskConfig::grasp_assist_aligns) say so.
TEST(DemoProvenance, NamesAligningPadsTurnedOff) {
  TaskConfig cfg;
  const std::string plain = demo_provenance("insert_pencil", cfg, 3, "oracle grasp mode 0");
  cfg.grasp_assist_aligns = false;
  const std::string off = demo_provenance("insert_pencil", cfg, 3, "oracle grasp mode 0");
  EXPECT_EQ(plain.find("aligning pads"), std::string::npos) << plain;
  EXPECT_NE(off.find("twin revision " + std::to_string(kTwinRevision) + " without aligning pads"),
            std::string::npos)
      << off;
}

// A Hang Mug demonstration says when its yaw came from the task's window; one drawn from the
// full circle (every file before the window, and TaskConfig::object_yaw "full") says nothing.
TEST(DemoProvenance, NamesHangMugsYawWindow) {
  TaskConfig cfg;
  const std::string window = demo_provenance("hang_mug", cfg, 3, "oracle grasp mode 0");
  EXPECT_NE(window.find("seed 3; object yaw in [135, 225) deg; oracle grasp mode 0"),
            std::string::npos)
      << window;
  EXPECT_TRUE(provenance_names_a_yaw_window(window));
  cfg.object_yaw = "full";
  const std::string full = demo_provenance("hang_mug", cfg, 3, "oracle grasp mode 0");
  EXPECT_EQ(full.find("object yaw"), std::string::npos) << full;
  EXPECT_FALSE(provenance_names_a_yaw_window(full));
  const std::string pencil = demo_provenance("insert_pencil", TaskConfig{}, 3, "oracle");
  EXPECT_EQ(pencil.find("object yaw"), std::string::npos) << pencil;
}

// A demonstration made with another rig than the default records the rig's cameras and
// says which rig it was; the default rig's provenance is the one above, unchanged.
TEST(OracleRollout, AroundRigIsRecordedInTheViewsAndTheProvenance) {
  TaskConfig cfg;
  RolloutOptions opt;
  opt.cameras = camera_rig_preset("around");
  opt.cameras.resize_ratio = 0.125;
  OracleRollout rollout("insert_pencil", cfg, opt);
  const RolloutResult r = rollout.run(2);
  ASSERT_TRUE(r.success);
  EXPECT_NE(r.episode.provenance.find("oracle grasp mode 2; camera rig around; twin revision"),
            std::string::npos)
      << r.episode.provenance;
  const auto cams = make_camera_rig(opt.cameras);
  ASSERT_EQ(r.episode.views.size(), cams.size());
  for (std::size_t v = 0; v < cams.size(); ++v) {
    EXPECT_EQ(r.episode.views[v].name, cams[v].name);
    const auto e = cams[v].extrinsic_matrix();
    for (int i = 0; i < 16; ++i) ASSERT_NEAR(r.episode.views[v].extrinsic[i], e[i], 1e-12) << v;
  }
  // The top views stand on the robot's side of the workspace (x < 0).
  EXPECT_LT(cams[2].camera_in_world().t[0], 0.0);
}

// RolloutOptions::grasp_mode: one mode for every seed (seed 2 would draw mode 2), recorded in
// the provenance; a mode the task's oracle does not have is an InitError naming it.
TEST(OracleRollout, AFixedGraspModeIsUsedForEverySeed) {
  TaskConfig cfg;
  RolloutOptions opt;
  opt.record_images = false;
  opt.grasp_mode = 0;
  OracleRollout rollout("insert_pencil", cfg, opt);
  const RolloutResult r = rollout.run(2);
  EXPECT_EQ(r.grasp_mode, 0);
  ASSERT_TRUE(r.success);
  EXPECT_NE(r.episode.provenance.find("oracle grasp mode 0;"), std::string::npos)
      << r.episode.provenance;
  RolloutOptions drawn = opt;
  drawn.grasp_mode = -1;
  const RolloutResult d = OracleRollout("insert_pencil", cfg, drawn).run(2);
  EXPECT_EQ(d.grasp_mode, 2);
  // The two runs differ: the grasp is taken at another point along the pencil.
  EXPECT_NE(r.trace, d.trace);
  opt.grasp_mode = 3;
  try {
    OracleRollout("insert_pencil", cfg, opt).run(2);
    ADD_FAILURE() << "grasp mode 3 was accepted";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("grasp mode 3"), std::string::npos) << e.what();
  }
}

TEST(OracleRollout, SuccessfulEpisodeRoundTripsThroughTheEpisodeFile) {
  TaskConfig cfg;
  RolloutOptions opt;
  opt.record_images = true;
  opt.cameras.resize_ratio = 0.125;  // 60 x 80 views: the full episode stays small and fast
  OracleRollout rollout("insert_pencil", cfg, opt);
  const RolloutResult r = rollout.run(2);
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.episode.frames, r.steps);
  const auto dir = std::filesystem::temp_directory_path() / "gendp_rollout_test";
  std::filesystem::create_directories(dir);
  const std::string path = episode_path(dir.string(), 2);
  write_episode(path, r.episode);
  const Episode back = read_episode(path);
  EXPECT_TRUE(same_episode(r.episode, back));
  // How it was made travels with the file (gendp_provenance), revisions included.
  EXPECT_EQ(back.provenance, r.episode.provenance);
  EXPECT_EQ(back.provenance,
            "twin demonstration: task insert_pencil, split train, fixture train, seed 2; oracle "
            "grasp mode 2; twin revision " +
                std::to_string(kTwinRevision) + ", oracle revision " +
                std::to_string(kOracleRevision));

  // The trace: one row per step, taken after it, so its TCP is the next frame's measured one;
  // the last row holds the criterion that success reports, and the pencil was carried.
  ASSERT_EQ(static_cast<int>(r.trace.size()), r.steps);
  for (int t = 0; t + 1 < r.steps; ++t) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_NEAR(r.trace[t][c], r.episode.ee_pos[(t + 1) * 7 + c], 1e-6) << t << " " << c;
    }
    ASSERT_NEAR(r.trace[t][3], r.episode.joint_pos[(t + 1) * 8 + 7], 1e-6) << t;
    // The TCP's orientation columns: the recorded frame's (Euler xyz) turn, w >= 0.
    const double* ee = &r.episode.ee_pos[(t + 1) * 7];
    const Eigen::Quaterniond recorded(euler_xyz_to_matrix(Eigen::Vector3d(ee[3], ee[4], ee[5])));
    const auto& row = r.trace[t];
    const Eigen::Quaterniond traced(row[15], row[12], row[13], row[14]);
    ASSERT_GE(row[15], 0.0f) << t;
    ASSERT_LT(traced.angularDistance(recorded), 1e-3) << t;
  }
  EXPECT_EQ(r.trace.back()[7], 1.0f);
  float z_max = -1.0f;
  for (const TraceRow& row : r.trace) z_max = std::max(z_max, row[6]);
  EXPECT_GT(z_max, r.trace.front()[6] + 0.03f);
  const std::string csv = (dir / "trace.csv").string();
  write_trace_csv(csv, r.trace);
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "step,tcp_x,tcp_y,tcp_z,gripper_width,object_x,object_y,object_z,success,object_qx,"
            "object_qy,object_qz,object_qw,tcp_qx,tcp_qy,tcp_qz,tcp_qw");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, r.steps);
  std::filesystem::remove_all(dir);
  try {
    write_trace_csv((dir / "missing" / "trace.csv").string(), r.trace);
    ADD_FAILURE() << "no error for an unwritable trace";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("missing/trace.csv"), std::string::npos) << e.what();
  }
}

TEST(OracleRollout, UnknownTaskIsAClearError) {
  EXPECT_THROW(OracleRollout("hang_cup", TaskConfig{}), InitError);
}

}  // namespace
}  // namespace gendp::sim
