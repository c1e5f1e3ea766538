// The training loop on a tiny synthetic task: the loss falls, validation is reported,
// resuming from a checkpoint is bit-exact, and the exported EMA weights drive the C++
// runtime to the libtorch EMA model's actions.
#include "train/policy_trainer.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/executor.h"
#include "core/init_error.h"
#include "core/policy.h"
#include "core/safetensors.h"
#include "kernels/philox.h"
#include "tests/support/policy_test_data.h"
#include "train/blas_threads.h"
#include "train/policy_export.h"
#include "train/torch_view.h"

namespace gendp::train {
namespace {

namespace fs = std::filesystem;

PolicyConfig tiny_policy() {
  return test::tiny_policy_config(64, 4, 16, 0.15f);
}

// An object (a blob of 48 points, semantic channel 1 on half of it) at a per-episode place;
// the demonstrated end effector moves in a straight line from a start pose to the object.
EpisodeTensors synthetic_episode(int index, int frames) {
  const int N = 64, C = 4, A = 10;
  std::vector<float> f(static_cast<std::size_t>(frames * C * N)), a(frames * A);
  std::uint32_t w[2];
  kernels::philox_uint32(77, static_cast<std::uint64_t>(index), 0, std::span<std::uint32_t>(w, 2));
  const float ox = -0.2f + 0.4f * static_cast<float>(w[0] % 1000) / 1000.f;
  const float oy = -0.2f + 0.4f * static_cast<float>(w[1] % 1000) / 1000.f;
  std::vector<float> jitter(static_cast<std::size_t>(N * 3));
  for (int t = 0; t < frames; ++t) {
    kernels::philox_normal(index, static_cast<std::uint64_t>(t), 0, jitter);
    const float s = static_cast<float>(t) / static_cast<float>(frames - 1);
    const float ex = 0.3f + (ox - 0.3f) * s, ey = 0.0f + (oy - 0.0f) * s;
    for (int i = 0; i < N; ++i) {
      const bool gripper = i >= 48;
      const float cx = gripper ? ex : ox, cy = gripper ? ey : oy, cz = gripper ? 0.2f : 0.05f;
      f[(t * C + 0) * N + i] = cx + 0.02f * jitter[i * 3];
      f[(t * C + 1) * N + i] = cy + 0.02f * jitter[i * 3 + 1];
      f[(t * C + 2) * N + i] = cz + 0.02f * jitter[i * 3 + 2];
      f[(t * C + 3) * N + i] = (!gripper && i < 24) ? 1.0f : 0.0f;
    }
    const float act[A] = {ex, ey, 0.2f - 0.1f * s, 1, 0, 0, 0, 1, 0, s > 0.8f ? 0.0f : 0.04f};
    for (int d = 0; d < A; ++d) a[t * A + d] = act[d];
  }
  EpisodeTensors e;
  e.name = "synthetic_" + std::to_string(index);
  e.fields = tensor_view(f.data(), {frames, C, N}).clone();
  e.actions = tensor_view(a.data(), {frames, A}).clone();
  return e;
}

std::vector<EpisodeTensors> episodes(int first, int count, int frames = 24) {
  std::vector<EpisodeTensors> v;
  for (int i = 0; i < count; ++i) v.push_back(synthetic_episode(first + i, frames));
  return v;
}

TrainConfig tiny_train(std::int64_t steps) {
  TrainConfig t;
  t.steps = steps;
  t.batch_size = 16;
  t.lr = 3e-3;
  t.warmup_steps = 20;
  t.checkpoint_every = 20;
  t.val_every = 50;
  t.val_batches = 2;
  t.log_every = 10;
  t.threads = 1;
  t.seed = 5;
  return t;
}

// An empty folder under the temp directory, removed with everything in it (checkpoints are
// MBs each) when the test ends.
struct ScratchDir {
  fs::path path;
  explicit ScratchDir(const std::string& name)
      : path(fs::temp_directory_path() / (name + std::to_string(::getpid()))) {
    fs::remove_all(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string string() const { return path.string(); }
};

double mean_batch_loss(PolicyTrainer& t) {
  double s = 0;
  for (int k = 1000; k < 1008; ++k) s += t.batch_loss(k);
  return s / 8;
}

TEST(PolicyTrainer, LossFallsByHalfAndValidationIsReported) {
  PolicyTrainer trainer(tiny_policy(), tiny_train(300), episodes(0, 4), episodes(100, 1));
  const double before = mean_batch_loss(trainer);
  std::vector<TrainProgress> log;
  const ScratchDir dir("gendp_train_loss");
  trainer.run(dir.string(), nullptr, [&](const TrainProgress& p) { log.push_back(p); });
  const double after = mean_batch_loss(trainer);
  std::printf("loss on 8 fixed batches: %.4f -> %.4f after 300 steps\n", before, after);
  EXPECT_LT(after, 0.5 * before);
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back().step, 300);
  int with_val = 0;
  for (const auto& p : log) {
    if (p.val_loss) {
      ++with_val;
      EXPECT_TRUE(std::isfinite(*p.val_loss));
      ASSERT_TRUE(p.val_action_mm.has_value());
      EXPECT_TRUE(std::isfinite(*p.val_action_mm) && *p.val_action_mm >= 0);
    }
  }
  EXPECT_EQ(with_val, 6);  // steps 50, 100, ..., 300
  // Sampled chunks move towards the held-out demonstration as the loss falls.
  const double first_mm = *std::find_if(log.begin(), log.end(), [](const TrainProgress& p) {
                             return p.val_action_mm.has_value();
                           })->val_action_mm;
  std::printf("validation action error: %.1f mm at step 50 -> %.1f mm at 300\n", first_mm,
              *log.back().val_action_mm);
  EXPECT_LT(*log.back().val_action_mm, first_mm);
  std::printf("validation loss at 300: %.4f\n", *log.back().val_loss);
}

std::vector<torch::Tensor> params(PolicyTrainer& t) {
  std::vector<torch::Tensor> v;
  for (const auto& p : t.network()->parameters()) v.push_back(p.detach().clone());
  return v;
}

TEST(PolicyTrainer, ResumeIsBitIdentical) {
  const ScratchDir sa("gendp_train_resume_a"), sb("gendp_train_resume_b");
  const fs::path &da = sa.path, &db = sb.path;
  PolicyTrainer a(tiny_policy(), tiny_train(41), episodes(0, 3), {});
  a.run(da.string(), nullptr, nullptr);
  ASSERT_TRUE(fs::exists(da / "step_20.pt"));

  PolicyTrainer b(tiny_policy(), tiny_train(41), episodes(0, 3), {});
  b.load_checkpoint((da / "step_20.pt").string());
  EXPECT_EQ(b.step(), 20);
  b.run(db.string(), nullptr, nullptr);
  const auto pa = params(a), pb = params(b);
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i])) << i;
  auto ea = a.ema_network(), eb = b.ema_network();
  const auto qa = ea->parameters(), qb = eb->parameters();
  for (std::size_t i = 0; i < qa.size(); ++i) EXPECT_TRUE(torch::equal(qa[i], qb[i])) << i;
  EXPECT_EQ(PolicyTrainer::latest_checkpoint(db.string()), (db / "step_41.pt").string());
}

// The planar-motion augmentation (train/scene_augmentation.h) draws per step, so a resumed
// augmented run is bit-identical too, and it does change what is learned.
TEST(PolicyTrainer, AugmentedRunResumesBitIdenticallyAndDiffersFromPlain) {
  const ScratchDir sa("gendp_train_aug_a"), sb("gendp_train_aug_b"), sc("gendp_train_aug_c");
  TrainConfig aug = tiny_train(41);
  aug.augment_shift_m = 0.02;
  aug.augment_yaw_deg = 5;
  PolicyTrainer a(tiny_policy(), aug, episodes(0, 3), {});
  a.run(sa.string(), nullptr, nullptr);
  PolicyTrainer b(tiny_policy(), aug, episodes(0, 3), {});
  b.load_checkpoint((sa.path / "step_20.pt").string());
  b.run(sb.string(), nullptr, nullptr);
  PolicyTrainer plain(tiny_policy(), tiny_train(41), episodes(0, 3), {});
  plain.run(sc.string(), nullptr, nullptr);
  const auto pa = params(a), pb = params(b), pp = params(plain);
  ASSERT_EQ(pa.size(), pb.size());
  bool differs = false;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_TRUE(torch::equal(pa[i], pb[i])) << i;
    differs = differs || !torch::equal(pa[i], pp[i]);
  }
  EXPECT_TRUE(differs);
}

// train.encoder_dropout reaches the trained network: in training mode its encoder is
// deterministic at 0 and not at the spec's 0.4; the learned weights differ.
TEST(PolicyTrainer, EncoderDropoutIsTheConfiguredOne) {
  TrainConfig none = tiny_train(41);
  none.encoder_dropout = 0;
  PolicyTrainer a(tiny_policy(), none, episodes(0, 3), {});
  PolicyTrainer b(tiny_policy(), tiny_train(41), episodes(0, 3), {});
  const auto fields = torch::rand({4, 4, 64});
  for (PolicyTrainer* t : {&a, &b}) {
    auto& enc = t->network()->obs_encoder;
    enc->train();
    const bool same = torch::equal(enc->forward(fields), enc->forward(fields));
    EXPECT_EQ(same, t == &a);
  }
  const ScratchDir sa("gendp_train_drop_a"), sb("gendp_train_drop_b");
  a.run(sa.string(), nullptr, nullptr);
  b.run(sb.string(), nullptr, nullptr);
  const auto pa = params(a), pb = params(b);
  bool differs = false;
  for (std::size_t i = 0; i < pa.size(); ++i) differs = differs || !torch::equal(pa[i], pb[i]);
  EXPECT_TRUE(differs);
}

TEST(PolicyTrainer, StopFlagCheckpointsWhereItStopped) {
  const ScratchDir sd("gendp_train_stop");
  const fs::path& d = sd.path;
  PolicyTrainer t(tiny_policy(), tiny_train(1000), episodes(0, 2), {});
  std::atomic<bool> stop{false};
  t.run(d.string(), &stop, [&](const TrainProgress& p) {
    if (p.step >= 30) stop = true;
  });
  EXPECT_EQ(t.step(), 30);
  EXPECT_EQ(PolicyTrainer::latest_checkpoint(d.string()), (d / "step_30.pt").string());
}

// OpenBLAS workers spin between calls and would take the cores train.threads leaves free.
TEST(PolicyTrainer, LeavesOpenBlasSingleThreaded) {
  if (!set_blas_threads(2)) GTEST_SKIP() << "the loaded BLAS is not OpenBLAS";
  if (blas_threads() < 2) GTEST_SKIP() << "OpenBLAS runs on one core here";
  const PolicyTrainer t(tiny_policy(), tiny_train(10), episodes(0, 2), {});
  EXPECT_EQ(blas_threads(), 1);
}

TEST(PolicyTrainer, ExportedEmaDrivesTheRuntimeToTheSameActions) {
  const PolicyConfig pc = tiny_policy();
  PolicyTrainer t(pc, tiny_train(60), episodes(0, 3), {});
  const ScratchDir dir("gendp_train_export");
  t.run(dir.string(), nullptr, nullptr);
  const std::string path = (dir.path / "export.safetensors").string();
  PolicyNet ema = t.ema_network();
  export_policy(ema, t.action_normalizer(), path, {{"gendp.task_config", "task: test\n"}});
  auto model = PolicyModel::load(path, pc);
  EXPECT_EQ(SafetensorsFile::read(path).metadata().at("gendp.task_config"), "task: test\n");
  EXPECT_THROW(export_policy(ema, t.action_normalizer(), path, {{"gendp.policy.horizon", "3"}}),
               InitError);
  fs::remove(path);

  const EpisodeTensors ep = synthetic_episode(500, 4);
  std::vector<std::vector<float>> frames(2);
  std::vector<const float*> ptrs;
  for (int f = 0; f < 2; ++f) {
    frames[f].resize(static_cast<std::size_t>(pc.encoder.in_channels * pc.encoder.num_points));
    copy_to_buffer(ep.fields[f], frames[f]);
    ptrs.push_back(frames[f].data());
  }
  PolicyData data(*model);
  SerialExecutor ex;
  const std::uint64_t seed = 9;
  ASSERT_TRUE(policy_step(*model, data, ptrs, seed, ex).ok());

  torch::NoGradGuard g;
  const int H = pc.horizon, D = pc.action_dim();
  auto philox = [&](std::uint64_t stream) {
    std::vector<float> v(static_cast<std::size_t>(H * D));
    kernels::philox_normal(seed, stream, 0, v);
    return tensor_view(v.data(), {1, H, D}).clone();
  };
  std::vector<torch::Tensor> noise;
  for (int k = 0; k < pc.diffusion.num_inference_steps; ++k) noise.push_back(philox(1 + k));
  const auto cond = ema->encode(ep.fields.slice(0, 0, 2).unsqueeze(0));
  const auto x0 = sample_actions(ema, cond, philox(0), noise);
  std::vector<float> theirs(static_cast<std::size_t>(H * D));
  copy_to_buffer(x0, theirs);
  double err = 0;
  for (std::size_t i = 0; i < theirs.size(); ++i) {
    err = std::max(err, std::abs(double(theirs[i]) - double(data.normalized_chunk()[i])));
  }
  std::printf("exported EMA: max |runtime - libtorch| = %.3g (normalised units)\n", err);
  EXPECT_LE(err, 1e-4);
}

// Episodes whose fields are all the same and whose actions go to a place set by a yaw the
// fields do not show: only a policy told the yaw (PolicyConfig::privileged) can fit them.
std::vector<EpisodeTensors> yaw_episodes(int count) {
  std::vector<EpisodeTensors> v;
  const EpisodeTensors base = synthetic_episode(0, 24);
  for (int i = 0; i < count; ++i) {
    const double yaw = 2 * M_PI * i / count;
    EpisodeTensors e;
    e.name = "yaw_" + std::to_string(i);
    e.fields = base.fields.clone();
    e.actions = base.actions.clone();
    e.actions.select(1, 0).fill_(0.15 * std::cos(yaw));
    e.actions.select(1, 1).fill_(0.15 * std::sin(yaw));
    e.privileged =
        torch::tensor({static_cast<float>(std::cos(yaw)), static_cast<float>(std::sin(yaw))});
    v.push_back(e);
  }
  return v;
}

// Sampled with fixed noise from each episode's first two frames and its privileged state: the
// direction of the mean executed xy from the origin, per episode.
std::vector<double> sampled_directions(PolicyTrainer& t, const std::vector<EpisodeTensors>& eps) {
  torch::NoGradGuard g;
  PolicyNet ema = t.ema_network();
  const PolicyConfig& pc = ema->config();
  torch::manual_seed(17);
  const auto x_t = torch::randn({1, pc.horizon, pc.action_dim()});
  std::vector<torch::Tensor> noise;
  for (int k = 0; k < pc.diffusion.num_train_timesteps; ++k) {
    noise.push_back(torch::randn({1, pc.horizon, pc.action_dim()}));
  }
  const auto& norm = t.action_normalizer();
  std::vector<double> out;
  for (const auto& e : eps) {
    const auto fields = e.fields.slice(0, 0, pc.n_obs_steps).unsqueeze(0);
    const auto cond = ema->encode(fields, e.privileged.unsqueeze(0));
    const auto x0 = sample_actions(ema, cond, x_t, noise)[0];
    const auto rows = x0.narrow(0, pc.action_start(), pc.n_action_steps);
    const double nx = rows.select(1, 0).mean().item<double>();
    const double ny = rows.select(1, 1).mean().item<double>();
    const double x = (nx - norm.offset()[0]) / norm.scale()[0];
    const double y = (ny - norm.offset()[1]) / norm.scale()[1];
    out.push_back(std::atan2(y, x));
  }
  return out;
}

// The denoiser reads the privileged floats: where the fields are the same for every episode
// and only the (privileged) yaw says where to go, the policy told the yaw sends each episode
// its own way. (Not told, it could not tell the episodes apart: same fields, same noise, so
// the same chunk for all.) ~1500 steps are needed; 600 leave the directions 30-60 deg apart.
TEST(PolicyTrainer, PrivilegedYawIsWhatTheDenoiserReads) {
  PolicyConfig told = tiny_policy();
  told.privileged = PrivilegedState::kObjectYaw;
  const int n = 6;
  const auto eps = yaw_episodes(n);
  PolicyTrainer with(told, tiny_train(1500), eps, {});
  const ScratchDir dir("gendp_train_yaw");
  with.run(dir.string(), nullptr, nullptr);
  const auto dirs = sampled_directions(with, eps);
  double mean_cos = 0;
  for (int i = 0; i < n; ++i) {
    const double yaw = 2 * M_PI * i / n;
    mean_cos += std::cos(dirs[i] - yaw) / n;
    std::printf("yaw %5.1f deg: sampled chunk towards %6.1f deg\n", yaw * 180 / M_PI,
                dirs[i] * 180 / M_PI);
  }
  std::printf("mean cos(sampled direction - yaw) = %.3f\n", mean_cos);
  EXPECT_GT(mean_cos, 0.9);
}

TEST(PolicyTrainer, PrivilegedStateIsCheckedPerEpisode) {
  PolicyConfig told = tiny_policy();
  told.privileged = PrivilegedState::kObjectYaw;
  auto missing = yaw_episodes(2);
  missing[1].privileged = torch::Tensor();
  std::string msg;
  try {
    PolicyTrainer t(told, tiny_train(10), missing, {});
  } catch (const InitError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("yaw_1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("object_yaw"), std::string::npos) << msg;
  auto nan = yaw_episodes(1);
  nan[0].privileged[0] = NAN;
  EXPECT_THROW(PolicyTrainer(told, tiny_train(10), nan, {}), InitError);
  EXPECT_THROW(PolicyTrainer(tiny_policy(), tiny_train(10), yaw_episodes(1), {}), InitError);
  TrainConfig turned = tiny_train(10);
  turned.augment_yaw_deg = 10;  // would turn the scene but not the yaw it is told
  EXPECT_THROW(PolicyTrainer(told, turned, yaw_episodes(1), {}), InitError);
}

TEST(PolicyTrainer, BadEpisodesNameTheEpisode) {
  auto eps = episodes(0, 2);
  eps[1].actions = eps[1].actions.slice(0, 0, 10);
  try {
    PolicyTrainer t(tiny_policy(), tiny_train(10), eps, {});
    FAIL();
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("synthetic_1"), std::string::npos) << e.what();
  }
  auto nan = episodes(0, 1);
  nan[0].fields[3][0][5] = NAN;
  EXPECT_THROW(PolicyTrainer(tiny_policy(), tiny_train(10), nan, {}), InitError);
  TrainConfig bad = tiny_train(10);
  bad.batch_size = 0;
  EXPECT_THROW(PolicyTrainer(tiny_policy(), bad, episodes(0, 1), {}), InitError);
}

}  // namespace
}  // namespace gendp::train
