#include "sim_bullet/view_recorder.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "core/init_error.h"
#include "platform/episode_file.h"
#include "sim_bullet/object_catalog.h"

namespace gendp::sim {
namespace {

// An episode recorded from the rig, written and read back: the frames and the recorded
// camera matrices survive, and a second recording with the same inputs is bit-identical.
Episode record(const ObjectInstance& mug, int frames) {
  RasterizerConfig cfg;
  cfg.depth_noise.enabled = true;
  cfg.depth_noise.seed = 11;
  ViewRecorder rec(make_camera_rig(), cfg);
  Episode e;
  rec.begin(e);
  TriangleMesh table = make_box({0.6, 0.6, 0.02}, kPartTable, Material{});
  for (int t = 0; t < frames; ++t) {
    Scene s;
    s.objects.push_back({&table, RigidTransform::translation({0, 0, -0.02}), 1});
    s.objects.push_back({&mug.mesh, RigidTransform::from_yaw(0.3 * t, {0.02 * t, 0.1, 0}), 2});
    rec.record(s, Lighting{}, e);
  }
  e.frames = rec.frames();
  e.joint_action_dim = 8;
  e.joint_pos_dim = e.joint_vel_dim = 7;
  e.full_joint_pos_dim = 9;
  e.ee_vel_dim = 6;
  const std::size_t T = frames;
  e.cartesian_action.assign(T * 7, 0.5);
  e.joint_action.assign(T * 8, 0.1);
  e.joint_pos.assign(T * 7, 0.2);
  e.full_joint_pos.assign(T * 9, 0.3);
  e.joint_vel.assign(T * 7, 0.0);
  e.ee_pos.assign(T * 7, 0.4);
  e.ee_vel.assign(T * 6, 0.0);
  e.robot_base_pose_in_world.assign(T * 16, 0.0);
  return e;
}

TEST(ViewRecorder, RecordsTheRigIntoAnEpisodeThatRoundTrips) {
  ObjectCatalog cat;
  const ObjectInstance mug = cat.make("mug_train_04");
  const Episode a = record(mug, 3), b = record(mug, 3);
  ASSERT_EQ(a.views.size(), 4u);
  EXPECT_EQ(a.height, 240);
  for (std::size_t v = 0; v < 4; ++v) {
    EXPECT_EQ(a.views[v].name, kSpecViewNames[v]);
    EXPECT_EQ(a.views[v].depth, b.views[v].depth);  // same seed, same noise
    EXPECT_EQ(a.views[v].color, b.views[v].color);
    const auto k = make_camera_rig()[v].intrinsic_matrix();
    for (int t = 0; t < 3; ++t)
      for (int i = 0; i < 9; ++i) EXPECT_EQ(a.views[v].intrinsic[t * 9 + i], k[i]);
  }
  // Frames differ over time (the mug moves).
  const std::size_t px = 240 * 320;
  EXPECT_FALSE(std::equal(a.views[0].color.begin(), a.views[0].color.begin() + px * 3,
                          a.views[0].color.begin() + px * 3));
  const auto dir =
      std::filesystem::temp_directory_path() / ("gendp_rec_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = episode_path(dir.string(), 0);
  write_episode(path, a);
  const Episode r = read_episode(path, {"left_bottom_view", "right_top_view"});
  EXPECT_EQ(r.frames, 3);
  for (std::size_t v = 0; v < 4; ++v) {
    const EpisodeView* rv = r.view(a.views[v].name);
    ASSERT_NE(rv, nullptr);
    EXPECT_EQ(rv->depth, a.views[v].depth);
    EXPECT_EQ(rv->extrinsic, a.views[v].extrinsic);
  }
  std::filesystem::remove_all(dir);
}

// render() + append_latest() is record(): the takeover demonstrations start recording after
// frames that were only rendered, and must carry the same noise stream as a recorded run.
TEST(ViewRecorder, AppendingTheLatestRenderIsRecording) {
  ObjectCatalog cat;
  const ObjectInstance mug = cat.make("mug_train_04");
  RasterizerConfig cfg;
  cfg.depth_noise.enabled = true;
  cfg.depth_noise.seed = 11;
  TriangleMesh table = make_box({0.6, 0.6, 0.02}, kPartTable, Material{});
  Scene s;
  s.objects.push_back({&table, RigidTransform::translation({0, 0, -0.02}), 1});
  s.objects.push_back({&mug.mesh, RigidTransform::from_yaw(0.3, {0.02, 0.1, 0}), 2});
  ViewRecorder a(make_camera_rig(), cfg), b(make_camera_rig(), cfg);
  Episode ea, eb;
  a.begin(ea);
  b.begin(eb);
  EXPECT_THROW(b.append_latest(eb), InitError);  // nothing rendered yet
  a.render(s, Lighting{});                       // a frame seen, not recorded
  b.render(s, Lighting{});
  a.record(s, Lighting{}, ea);
  b.render(s, Lighting{});
  b.append_latest(eb);
  EXPECT_EQ(a.frames(), 1);
  EXPECT_EQ(b.frames(), 1);
  for (std::size_t v = 0; v < 4; ++v) {
    EXPECT_EQ(ea.views[v].depth, eb.views[v].depth);
    EXPECT_EQ(ea.views[v].color, eb.views[v].color);
    EXPECT_EQ(ea.views[v].extrinsic, eb.views[v].extrinsic);
  }
  Episode other;
  EXPECT_THROW(b.append_latest(other), InitError);  // not begun
}

TEST(ViewRecorder, RejectsMixedCameraSizes) {
  auto cams = make_camera_rig();
  cams[1].height = 120;
  EXPECT_THROW(ViewRecorder(cams, {}), InitError);
  EXPECT_THROW(ViewRecorder({}, {}), InitError);
  ViewRecorder rec(make_camera_rig(), {});
  Episode e;
  rec.begin(e);
  EXPECT_THROW(rec.begin(e), InitError);
}

}  // namespace
}  // namespace gendp::sim
