// Episodes on disk -> cached field tensors: shapes, the Euler -> 6-D action conversion, the
// cache (hit, invalidation by config), and named errors / --skip-bad for bad episodes.
#include "train/episode_dataset.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/color_backbone.h"
#include "core/init_error.h"
#include "core/rotation_repr.h"
#include "tests/support/field_frame.h"
#include "tests/support/policy_test_data.h"
#include "tests/support/robot_test_assets.h"
#include "train/policy_trainer.h"

namespace gendp::train {
namespace {

namespace fs = std::filesystem;

struct Dirs {
  fs::path root, data, cache;
  Dirs() {
    root = fs::temp_directory_path() / ("gendp_dataset_" + std::to_string(::getpid()));
    fs::remove_all(root);
    data = root / "data";
    cache = root / "cache";
    fs::create_directories(data);
  }
  ~Dirs() { fs::remove_all(root); }
};

const test::FieldScene kScene;

Episode scene_episode(int frames, double yaw0) {
  Episode e;
  e.frames = frames;
  e.height = kScene.height;
  e.width = kScene.width;
  e.arms = 1;
  e.joint_action_dim = 8;
  e.joint_pos_dim = 7;
  e.full_joint_pos_dim = 8;
  e.joint_vel_dim = 7;
  e.ee_vel_dim = 6;
  for (int t = 0; t < frames; ++t) {
    const double a[7] = {0.3 + 0.01 * t, -0.1, 0.2, 3.1, 0.1 * t, yaw0 + 0.2 * t, 0.04};
    e.cartesian_action.insert(e.cartesian_action.end(), a, a + 7);
    e.ee_pos.insert(e.ee_pos.end(), a, a + 7);
    e.joint_action.insert(e.joint_action.end(), test::kPandaReady.begin(), test::kPandaReady.end());
    e.full_joint_pos.insert(e.full_joint_pos.end(), test::kPandaReady.begin(),
                            test::kPandaReady.end());
    e.joint_pos.insert(e.joint_pos.end(), test::kPandaReady.begin(), test::kPandaReady.begin() + 7);
    e.joint_vel.insert(e.joint_vel.end(), 7, 0.0);
    e.ee_vel.insert(e.ee_vel.end(), 6, 0.0);
    const double base[16] = {1, 0, 0, 0.45, 0, 1, 0, 0.05, 0, 0, 1, 0.03, 0, 0, 0, 1};
    e.robot_base_pose_in_world.insert(e.robot_base_pose_in_world.end(), base, base + 16);
  }
  const char* names[] = {"view0", "view1", "view2", "view3"};
  for (int v = 0; v < kScene.views(); ++v) {
    EpisodeView ev;
    ev.name = names[v];
    const auto depth = kScene.depth(v);
    const auto k = kScene.intrinsic();
    const auto x = kScene.world_in_camera(v);
    for (int t = 0; t < frames; ++t) {
      ev.depth.insert(ev.depth.end(), depth.begin(), depth.end());
      ev.color.insert(ev.color.end(), depth.size() * 3, static_cast<std::uint8_t>(60 + 40 * v));
      ev.intrinsic.insert(ev.intrinsic.end(), k.begin(), k.end());
      ev.extrinsic.insert(ev.extrinsic.end(), x.begin(), x.end());
    }
    e.views.push_back(ev);
  }
  return e;
}

DatasetSpec spec_for(const fs::path& cache) {
  DatasetSpec s;
  s.pipeline.field = test::scene_config(kScene, 400, 100, 2, 8, 12, 16);
  s.pipeline.gripper.num_points = 100;
  s.pipeline.robot_cloud.total_points = 2000;
  s.urdf_path = test::panda_urdf_path();
  s.make_backbone = [] {
    return std::make_unique<ColorPoolBackbone>(
        BackboneShape{kScene.height, kScene.width, 12, 16, 8});
  };
  s.backbone_key = "color-pool";
  s.reference_descriptors = {1, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0};
  s.cache_dir = cache.string();
  return s;
}

TEST(EpisodeDataset, FieldsActionsAndCache) {
  Dirs d;
  write_episode(episode_path(d.data.string(), 2), scene_episode(3, 0.5));
  write_episode(episode_path(d.data.string(), 10), scene_episode(2, -1.0));
  const auto files = list_episode_files(d.data.string());
  ASSERT_EQ(files.size(), 2u);
  EXPECT_NE(files[0].find("episode_2.hdf5"), std::string::npos);  // numeric order

  DatasetReport r1;
  const auto a = load_episode_tensors(files, spec_for(d.cache), false, &r1);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(r1.cache_hits, 0);
  EXPECT_EQ(r1.frames, 5);
  EXPECT_EQ(a[0].fields.sizes(), (std::vector<std::int64_t>{3, 5, 400}));
  EXPECT_EQ(a[0].actions.sizes(), (std::vector<std::int64_t>{3, 10}));
  // Action = xyz, rot6d of the Euler angles, gripper.
  const Rot6d r6 = euler_xyz_to_rot6d(Eigen::Vector3d(3.1, 0.1, 0.5 + 0.2));
  const float* act = a[0].actions[1].data_ptr<float>();
  EXPECT_FLOAT_EQ(act[0], 0.31f);
  for (int k = 0; k < 6; ++k) EXPECT_FLOAT_EQ(act[3 + k], static_cast<float>(r6[k])) << k;
  EXPECT_FLOAT_EQ(act[9], 0.04f);

  DatasetReport r2;
  const auto b = load_episode_tensors(files, spec_for(d.cache), false, &r2);
  EXPECT_EQ(r2.cache_hits, 2);
  for (int i = 0; i < 2; ++i) {
    EXPECT_TRUE(torch::equal(a[i].fields, b[i].fields));
    EXPECT_TRUE(torch::equal(a[i].actions, b[i].actions));
  }
  // A config change is a new cache entry, not a stale hit.
  DatasetSpec changed = spec_for(d.cache);
  changed.pipeline.field.voxel_size = 0.004f;
  DatasetReport r3;
  load_episode_tensors(files, changed, false, &r3);
  EXPECT_EQ(r3.cache_hits, 0);
  // No temporaries left in the cache folder.
  for (const auto& e : fs::directory_iterator(d.cache)) {
    EXPECT_EQ(e.path().extension(), ".safetensors") << e.path();
  }
}

TEST(EpisodeDataset, BadEpisodesAreNamedOrSkipped) {
  Dirs d;
  write_episode(episode_path(d.data.string(), 0), scene_episode(2, 0.0));
  // Truncated copy.
  write_episode(episode_path(d.data.string(), 1), scene_episode(2, 0.0));
  const auto p1 = episode_path(d.data.string(), 1);
  fs::resize_file(p1, fs::file_size(p1) / 2);
  // An episode missing a view the field needs.
  Episode missing = scene_episode(2, 0.0);
  missing.views.pop_back();
  write_episode(episode_path(d.data.string(), 2), missing);

  const auto files = list_episode_files(d.data.string());
  try {
    load_episode_tensors(files, spec_for(d.cache), false, nullptr);
    FAIL() << "expected an error";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("episode_1.hdf5"), std::string::npos) << e.what();
  }
  DatasetReport r;
  const auto ok = load_episode_tensors(files, spec_for(d.cache), true, &r);
  EXPECT_EQ(ok.size(), 1u);
  EXPECT_EQ(r.skipped, 2);
  ASSERT_EQ(r.skipped_messages.size(), 2u);
  EXPECT_NE(r.skipped_messages[1].find("view3"), std::string::npos) << r.skipped_messages[1];
  EXPECT_THROW(list_episode_files((d.root / "nope").string()), InitError);
}

// Issue 6's tiny dataset: a few short episodes written to disk, read back through the
// same loader `gendp train` uses (fields computed by the core builder, Euler actions -> 10-D),
// trained for a few hundred steps: the loss halves and the held-out episode's validation
// loss is reported.
TEST(EpisodeDataset, TinyEpisodeFilesTrainAndLossHalves) {
  Dirs d;
  for (int k = 0; k < 5; ++k) {
    write_episode(episode_path(d.data.string(), k), scene_episode(10, -1.0 + 0.5 * k));
  }
  const auto files = list_episode_files(d.data.string());
  const std::vector<std::string> train_files(files.begin(), files.begin() + 4);
  const std::vector<std::string> val_files(files.begin() + 4, files.end());
  DatasetReport r;
  auto train_eps = load_episode_tensors(train_files, spec_for(d.cache), false, &r);
  auto val_eps = load_episode_tensors(val_files, spec_for(d.cache), false, &r);
  ASSERT_EQ(train_eps.size(), 4u);
  ASSERT_EQ(val_eps.size(), 1u);

  const PolicyConfig c = test::tiny_policy_config(400, 5, 32, 0.1f);  // xyz + 2 semantic
  TrainConfig t;
  t.steps = 300;
  t.batch_size = 16;
  t.lr = 3e-3;
  t.warmup_steps = 20;
  t.checkpoint_every = 300;
  t.val_every = 100;
  t.val_batches = 2;
  t.threads = 1;
  t.seed = 3;
  PolicyTrainer trainer(c, t, std::move(train_eps), std::move(val_eps));
  auto mean_loss = [&] {
    double s = 0;
    for (int k = 1000; k < 1008; ++k) s += trainer.batch_loss(k);
    return s / 8;
  };
  const double before = mean_loss();
  std::vector<TrainProgress> log;
  trainer.run((d.root / "ckpt").string(), nullptr,
              [&](const TrainProgress& p) { log.push_back(p); });
  const double after = mean_loss();
  std::printf("episode files: loss on 8 fixed batches %.4f -> %.4f after 300 steps\n", before,
              after);
  EXPECT_LT(after, 0.5 * before);
  ASSERT_FALSE(log.empty());
  ASSERT_TRUE(log.back().val_loss.has_value());
  EXPECT_TRUE(std::isfinite(*log.back().val_loss));
  std::printf("held-out episode validation loss: %.4f\n", *log.back().val_loss);
}

}  // namespace
}  // namespace gendp::train
