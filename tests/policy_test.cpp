// The policy runtime: config validation, the weight file's checks, and the step's contract
// (zero allocations, determinism, thread-count independence, NaN handling). Numerical
// agreement with the libtorch model is tests/torch/policy_parity_test.cpp.
#include "core/policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/init_error.h"
#include "core/safetensors.h"
#include "kernels/half_float.h"
#include "platform/thread_pool.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/policy_test_data.h"

namespace gendp {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("gendp_policy_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string init_error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

// A small config so the runtime tests are quick; same structure as the presets.
PolicyConfig small_config() {
  return test::small_policy_config();
}

// small_config with a 100-point gripper block and two semantic channels read as part
// centroids above floor 0.5, xyz x 20.
PolicyConfig two_part_config() {
  PolicyConfig c = small_config();
  c.encoder.gripper_points = 100;
  c.encoder.in_channels = 5;  // two semantic channels
  c.encoder.part_centroids = true;
  c.encoder.part_centroid_floor = 0.5f;
  c.encoder.xyz_scale = 20;
  return c;
}

TEST(PolicyConfig, PresetsValidate) {
  EXPECT_NO_THROW(PolicyConfig::paper().validate());
  EXPECT_NO_THROW(PolicyConfig::cpu().validate());
  const PolicyConfig p = PolicyConfig::paper();
  EXPECT_EQ(p.encoder.sa1.npoint, 512);
  EXPECT_FLOAT_EQ(p.encoder.sa2.radius, 0.08f);
  EXPECT_EQ(p.encoder.sa3_mlp.back(), 1024);
  EXPECT_EQ(p.unet.down_dims, (std::vector<int>{512, 1024, 2048}));
  EXPECT_EQ(p.global_cond_dim(), 512);
  EXPECT_EQ(p.cond_dim(), 128 + 512);
}

TEST(PolicyConfig, ErrorsNameTheField) {
  struct Case {
    std::function<void(PolicyConfig&)> edit;
    const char* field;
  };
  const Case cases[] = {
      {[](PolicyConfig& c) { c.encoder.in_channels = 2; }, "encoder.in_channels"},
      {[](PolicyConfig& c) { c.encoder.sa1.npoint = 5000; }, "encoder.sa1.npoint"},
      {[](PolicyConfig& c) { c.encoder.sa2.npoint = 600; }, "encoder.sa2.npoint"},
      {[](PolicyConfig& c) { c.encoder.sa2.radius = -1; }, "encoder.sa2.radius"},
      {[](PolicyConfig& c) { c.encoder.sa1.mlp.clear(); }, "encoder.sa1.mlp"},
      {[](PolicyConfig& c) { c.encoder.sa3_mlp[1] = 0; }, "encoder.sa3_mlp[1]"},
      {[](PolicyConfig& c) { c.unet.n_groups = 7; }, "unet.n_groups"},
      {[](PolicyConfig& c) { c.unet.kernel_size = 4; }, "unet.kernel_size"},
      {[](PolicyConfig& c) { c.unet.step_embed_dim = 5; }, "unet.step_embed_dim"},
      {[](PolicyConfig& c) { c.horizon = 10; }, "horizon"},
      {[](PolicyConfig& c) { c.n_action_steps = 16; }, "n_action_steps"},
      {[](PolicyConfig& c) { c.diffusion.num_inference_steps = 101; },
       "diffusion.num_inference_steps"},
      {[](PolicyConfig& c) { c.threads = 0; }, "threads"},
      {[](PolicyConfig& c) { c.encoder.gripper_points = 5000; }, "encoder.gripper_points"},
      {[](PolicyConfig& c) { c.encoder.pose_points = 1; }, "encoder.pose_points"},
  };
  for (const Case& k : cases) {
    PolicyConfig c = PolicyConfig::paper();
    k.edit(c);
    const std::string msg = init_error_of([&] { c.validate(); });
    EXPECT_NE(msg.find(k.field), std::string::npos) << k.field << ": " << msg;
  }
}

TEST(PolicyWeights, NamesFollowTheAuthorsModules) {
  const auto specs = policy_tensor_specs(PolicyConfig::paper());
  auto shape_of = [&](const std::string& name) -> std::vector<std::int64_t> {
    for (const auto& s : specs) {
      if (s.name == name) return s.shape;
    }
    return {};
  };
  using V = std::vector<std::int64_t>;
  EXPECT_EQ(shape_of("obs_encoder.sa1.mlp_convs.0.weight"), (V{64, 6, 1, 1}));
  EXPECT_EQ(shape_of("obs_encoder.sa2.mlp_convs.0.weight"), (V{128, 131, 1, 1}));
  EXPECT_EQ(shape_of("obs_encoder.sa3.mlp_convs.0.weight"), (V{256, 259, 1, 1}));
  EXPECT_EQ(shape_of("obs_encoder.fc1.weight"), (V{512, 1024}));
  EXPECT_EQ(shape_of("obs_encoder.fc2.weight"), (V{256, 512}));
  EXPECT_EQ(shape_of("model.diffusion_step_encoder.1.weight"), (V{512, 128}));
  EXPECT_EQ(shape_of("model.diffusion_step_encoder.3.weight"), (V{128, 512}));
  EXPECT_EQ(shape_of("model.down_modules.0.0.blocks.0.block.0.weight"), (V{512, 10, 5}));
  EXPECT_EQ(shape_of("model.down_modules.0.0.blocks.0.block.1.weight"), (V{512}));
  EXPECT_EQ(shape_of("model.down_modules.0.0.cond_encoder.1.weight"), (V{1024, 640}));
  EXPECT_EQ(shape_of("model.down_modules.0.0.residual_conv.weight"), (V{512, 10, 1}));
  EXPECT_EQ(shape_of("model.down_modules.0.2.conv.weight"), (V{512, 512, 3}));
  EXPECT_TRUE(shape_of("model.down_modules.2.2.conv.weight").empty());  // last: Identity
  EXPECT_TRUE(shape_of("model.down_modules.0.1.residual_conv.weight").empty());
  EXPECT_EQ(shape_of("model.mid_modules.0.cond_encoder.1.weight"), (V{4096, 640}));
  EXPECT_EQ(shape_of("model.up_modules.0.0.blocks.0.block.0.weight"), (V{1024, 4096, 5}));
  EXPECT_EQ(shape_of("model.up_modules.0.2.conv.weight"), (V{1024, 1024, 4}));
  EXPECT_EQ(shape_of("model.up_modules.1.0.residual_conv.weight"), (V{512, 2048, 1}));
  EXPECT_EQ(shape_of("model.final_conv.0.block.0.weight"), (V{512, 512, 5}));
  EXPECT_EQ(shape_of("model.final_conv.1.weight"), (V{10, 512, 1}));
}

class PolicyFile : public ::testing::Test {
 protected:
  void SetUp() override { config_ = small_config(); }
  void TearDown() override {
    for (const auto& p : paths_) std::filesystem::remove(p);
  }
  std::string path(const std::string& name) {
    paths_.push_back(temp_path(name));
    return paths_.back();
  }
  // Writes the random tensors with `edit` applied to the tensor list and metadata.
  std::string write_edited(
      const std::string& name,
      const std::function<void(std::vector<TensorToWrite>&,
                               std::map<std::string, std::string, std::less<>>&)>& edit) {
    tensors_ = test::random_policy_tensors(config_, 3);
    std::vector<TensorToWrite> list;
    for (const auto& s : policy_tensor_specs(config_)) {
      list.push_back(
          {s.name, Dtype::kF32, s.shape, std::as_bytes(std::span<const float>(tensors_[s.name]))});
    }
    auto meta = policy_metadata(config_, test::test_action_normalizer(config_));
    edit(list, meta);
    const std::string p = path(name);
    write_safetensors(p, list, meta);
    return p;
  }
  std::string load_error(const std::string& p) {
    return init_error_of([&] { PolicyWeights::load(p, config_); });
  }

  PolicyConfig config_;
  std::map<std::string, std::vector<float>> tensors_;
  std::vector<std::string> paths_;
  std::vector<std::uint16_t> half_;
};

TEST_F(PolicyFile, RoundTripKeepsEveryValueAndTheNormaliser) {
  const std::string p = path("ok.safetensors");
  const auto tensors = test::random_policy_tensors(config_, 9);
  write_policy_weights(p, config_, test::test_action_normalizer(config_), tensors);
  const PolicyWeights w = PolicyWeights::load(p, config_);
  for (const auto& [name, values] : tensors) {
    const auto got = w.tensor(name);
    ASSERT_EQ(got.size(), values.size()) << name;
    for (std::size_t i = 0; i < values.size(); ++i) ASSERT_EQ(got[i], values[i]) << name << i;
  }
  const auto norm = test::test_action_normalizer(config_);
  for (std::size_t d = 0; d < norm.dim(); ++d) {
    EXPECT_EQ(w.action_normalizer().min()[d], norm.min()[d]);
    EXPECT_EQ(w.action_normalizer().max()[d], norm.max()[d]);
  }
}

TEST_F(PolicyFile, MissingTensorIsNamed) {
  const auto p = write_edited("missing.safetensors", [](auto& list, auto&) {
    std::erase_if(list, [](const TensorToWrite& t) {
      return t.name == "model.mid_modules.1.cond_encoder.1.bias";
    });
  });
  const std::string msg = load_error(p);
  EXPECT_NE(msg.find("model.mid_modules.1.cond_encoder.1.bias"), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing"), std::string::npos) << msg;
}

TEST_F(PolicyFile, ExtraTensorIsNamed) {
  static const float extra[4] = {1, 2, 3, 4};
  const auto p = write_edited("extra.safetensors", [](auto& list, auto&) {
    list.push_back(
        {"obs_encoder.bn1.weight", Dtype::kF32, {4}, std::as_bytes(std::span<const float>(extra))});
  });
  const std::string msg = load_error(p);
  EXPECT_NE(msg.find("obs_encoder.bn1.weight"), std::string::npos) << msg;
}

TEST_F(PolicyFile, WrongShapeIsNamed) {
  const auto p = write_edited("shape.safetensors", [](auto& list, auto&) {
    for (auto& t : list) {
      if (t.name == "obs_encoder.fc2.weight") {
        std::swap(t.shape[0], t.shape[1]);
      }
    }
  });
  const std::string msg = load_error(p);
  EXPECT_NE(msg.find("obs_encoder.fc2.weight"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected F32"), std::string::npos) << msg;
}

TEST_F(PolicyFile, WrongDtypeIsNamed) {
  const auto p = write_edited("dtype.safetensors", [this](auto& list, auto&) {
    for (auto& t : list) {
      if (t.name == "model.final_conv.1.bias") {
        half_.assign(t.bytes.size() / 4, 0x3f80);  // BF16 ones, same element count
        t.dtype = Dtype::kBF16;
        t.bytes = std::as_bytes(std::span<const std::uint16_t>(half_));
      }
    }
  });
  const std::string msg = load_error(p);
  EXPECT_NE(msg.find("model.final_conv.1.bias"), std::string::npos) << msg;
  EXPECT_NE(msg.find("BF16"), std::string::npos) << msg;
}

// Bundled policies may be F16: every tensor loads as its F16 rounding.
TEST_F(PolicyFile, HalfPrecisionFileLoadsAsRoundedWeights) {
  const std::string p = path("half.safetensors");
  const auto tensors = test::random_policy_tensors(config_, 3);
  write_policy_weights(p, config_, test::test_action_normalizer(config_), tensors, {}, true);
  const PolicyWeights w = PolicyWeights::load(p, config_);
  for (const auto& [name, v] : tensors) {
    const auto got = w.tensor(name);
    ASSERT_EQ(got.size(), v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      const float want = kernels::f16_to_f32_scalar(kernels::f32_to_f16_scalar(v[i]));
      ASSERT_EQ(got[i], want) << name << " " << i;
    }
  }
}

TEST_F(PolicyFile, MetadataThatDisagreesWithTheConfigIsNamed) {
  const auto p = write_edited(
      "meta.safetensors", [](auto&, auto& meta) { meta["gendp.policy.unet.kernel_size"] = "3"; });
  const std::string msg = load_error(p);
  EXPECT_NE(msg.find("gendp.policy.unet.kernel_size"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'3'"), std::string::npos) << msg;

  const auto p2 = write_edited(
      "meta2.safetensors", [](auto&, auto& meta) { meta.erase("gendp.policy.encoder.padding"); });
  EXPECT_NE(load_error(p2).find("gendp.policy.encoder.padding"), std::string::npos);

  const auto p3 = write_edited(
      "meta3.safetensors", [](auto&, auto& meta) { meta["gendp.normalizer.action.min"] = "0,1"; });
  EXPECT_NE(load_error(p3).find("gendp.normalizer.action.min"), std::string::npos);

  const auto p4 = write_edited(
      "meta4.safetensors", [](auto&, auto& meta) { meta["gendp.policy.unet.attention"] = "true"; });
  EXPECT_NE(load_error(p4).find("unexpected metadata key 'gendp.policy.unet.attention'"),
            std::string::npos);

  const auto p5 =
      write_edited("meta5.safetensors", [](auto&, auto& meta) { meta.erase("gendp.format"); });
  EXPECT_NE(load_error(p5).find("gendp.format"), std::string::npos);
}

TEST_F(PolicyFile, ConfigThatDisagreesWithTheFileIsNamed) {
  const std::string p = test::write_random_policy(config_, path("cfg.safetensors"), 4);
  PolicyConfig other = config_;
  other.encoder.padding = kernels::BallQueryPadding::kMinusOne;
  const std::string msg = init_error_of([&] { PolicyWeights::load(p, other); });
  EXPECT_NE(msg.find("gendp.policy.encoder.padding"), std::string::npos) << msg;
  EXPECT_NE(msg.find("minus_one"), std::string::npos) << msg;
}

TEST_F(PolicyFile, NonFiniteWeightIsNamed) {
  const auto p = write_edited("nan.safetensors", [this](auto& list, auto&) {
    for (auto& t : list) {
      if (t.name == "obs_encoder.fc1.bias") {
        tensors_["obs_encoder.fc1.bias"][2] = std::numeric_limits<float>::quiet_NaN();
        t.bytes = std::as_bytes(std::span<const float>(tensors_["obs_encoder.fc1.bias"]));
      }
    }
  });
  EXPECT_NE(load_error(p).find("obs_encoder.fc1.bias"), std::string::npos);
}

class PolicyRuntime : public ::testing::Test {
 protected:
  void load(const PolicyConfig& c) {
    config_ = c;
    path_ = temp_path("runtime.safetensors");
    test::write_random_policy(config_, path_, 11);
    model_ = PolicyModel::load(path_, config_);
    std::filesystem::remove(path_);
    frames_data_ = {test::random_field(config_, 1), test::random_field(config_, 2)};
    frames_ = {frames_data_[0].data(), frames_data_[1].data()};
  }
  PolicyConfig config_;
  std::string path_;
  std::unique_ptr<const PolicyModel> model_;
  std::vector<std::vector<float>> frames_data_;
  std::vector<const float*> frames_;
  SerialExecutor serial_;
};

TEST_F(PolicyRuntime, StepReturnsAChunkAndTheStepsToExecute) {
  load(small_config());
  PolicyData data(*model_);
  ASSERT_TRUE(policy_step(*model_, data, frames_, 7, serial_).ok());
  ASSERT_TRUE(data.has_action());
  const auto D = static_cast<std::size_t>(config_.action_dim());
  ASSERT_EQ(data.chunk().size(), 16 * D);
  ASSERT_EQ(data.execute().size(), 8 * D);
  EXPECT_EQ(data.execute().data(), data.chunk().data() + 1 * D);  // from step n_obs - 1
  ASSERT_EQ(data.execute_decoded().size(), 8u);
  const auto& norm = model_->weights().action_normalizer();
  for (std::size_t i = 0; i < data.chunk().size(); ++i) {
    const float y = data.normalized_chunk()[i];
    ASSERT_TRUE(y >= -1.0f && y <= 1.0f) << i << " " << y;  // clip_sample on the last x0
    const std::size_t d = i % D;
    EXPECT_NEAR(data.chunk()[i], (y - norm.offset()[d]) / norm.scale()[d], 1e-6f);
  }
  // Decoded xyz and gripper are the chunk's values; rotations are orthonormal.
  const ArmAction& a = data.decoded()[3];
  EXPECT_EQ(a.xyz[1], data.chunk()[3 * D + 1]);
  EXPECT_EQ(a.gripper, data.chunk()[3 * D + 9]);
  double col = 0;
  for (int r = 0; r < 3; ++r) col += double(a.rotation[3 * r]) * a.rotation[3 * r];
  EXPECT_NEAR(col, 1.0, 1e-6);
}

TEST_F(PolicyRuntime, SameSeedSameActionsOtherSeedOtherActions) {
  load(small_config());
  PolicyData a(*model_), b(*model_);
  ASSERT_TRUE(policy_step(*model_, a, frames_, 42, serial_).ok());
  ASSERT_TRUE(policy_step(*model_, b, frames_, 42, serial_).ok());
  const std::vector<float> first(a.chunk().begin(), a.chunk().end());
  EXPECT_TRUE(std::equal(first.begin(), first.end(), b.chunk().begin()));
  ASSERT_TRUE(policy_step(*model_, a, frames_, 42, serial_).ok());  // a re-run on used data
  EXPECT_TRUE(std::equal(first.begin(), first.end(), a.chunk().begin()));
  ASSERT_TRUE(policy_step(*model_, b, frames_, 43, serial_).ok());
  EXPECT_FALSE(std::equal(first.begin(), first.end(), b.chunk().begin()));
}

TEST_F(PolicyRuntime, TwoThreadsGiveTheSameActionsAsOne) {
  for (SamplerKind kind : {SamplerKind::kDdim, SamplerKind::kDdpm}) {
    PolicyConfig c = small_config();
    c.unet.down_dims = {64, 256};  // large enough for the parallel conv split (2 M MACs)
    c.diffusion.sampler = kind;
    c.threads = 2;
    load(c);
    PolicyData one(*model_), two(*model_);
    ThreadPool pool(2);
    ASSERT_TRUE(policy_step(*model_, one, frames_, 5, serial_).ok());
    ASSERT_TRUE(policy_step(*model_, two, frames_, 5, pool).ok());
    EXPECT_TRUE(std::equal(one.chunk().begin(), one.chunk().end(), two.chunk().begin()))
        << sampler_name(kind);
    EXPECT_TRUE(
        std::equal(one.global_cond().begin(), one.global_cond().end(), two.global_cond().begin()));
  }
}

TEST_F(PolicyRuntime, HundredStepsAllocateNothing) {
  PolicyConfig c = PolicyConfig::cpu();
  c.diffusion.num_inference_steps = 2;  // short schedule: the loop structure is the same
  c.threads = 2;
  load(c);
  PolicyData data(*model_);
  ThreadPool pool(2);
  ASSERT_TRUE(policy_step(*model_, data, frames_, 0, pool).ok());  // warm-up
  test::AllocCounter counter;
  int ok = 0;
  for (int i = 0; i < 100; ++i) {
    frames_data_[i % 2][5] += 0.001f;  // a different observation each step
    ok += policy_step(*model_, data, frames_, static_cast<std::uint64_t>(i), pool).ok();
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(ok, 100);
}

// Pose points (PointEncoderConfig::pose_points): the frame's feature ends with the xyz of the
// slice middles of the gripper block, times xyz_scale, and the metadata names both keys.
TEST_F(PolicyRuntime, PosePointsAppendTheGripperXyz) {
  PolicyConfig c = small_config();
  c.encoder.gripper_points = 100;
  c.encoder.pose_points = 4;
  c.encoder.xyz_scale = 20;
  EXPECT_EQ(c.encoder.feature_dim(), c.encoder.out_dim + 12);
  EXPECT_EQ(c.global_cond_dim(), c.n_obs_steps * (c.encoder.out_dim + 12));
  const int n = c.encoder.num_points;
  for (int j = 0; j < 4; ++j) EXPECT_EQ(c.encoder.pose_point_index(j), n - 100 + 12 + 25 * j);
  EXPECT_EQ(c.architecture_metadata().at("gendp.policy.encoder.pose_points"), "4");
  EXPECT_EQ(c.architecture_metadata().at("gendp.policy.encoder.gripper_points"), "100");
  EXPECT_FALSE(small_config().architecture_metadata().count("gendp.policy.encoder.pose_points"));
  load(c);
  PolicyData data(*model_);
  ASSERT_TRUE(policy_step(*model_, data, frames_, 3, serial_).ok());
  const auto dim = static_cast<std::size_t>(c.encoder.feature_dim());
  for (int f = 0; f < c.n_obs_steps; ++f) {
    for (int j = 0; j < 4; ++j) {
      for (int d = 0; d < 3; ++d) {
        const float want =
            frames_data_[static_cast<std::size_t>(f)]
                        [static_cast<std::size_t>(d * n + c.encoder.pose_point_index(j))] *
            20.0f;
        EXPECT_EQ(data.global_cond()[f * dim + static_cast<std::size_t>(c.encoder.out_dim) +
                                     static_cast<std::size_t>(3 * j + d)],
                  want);
      }
    }
  }
  // A file written without pose points does not load under a config with them.
  const std::string p =
      test::write_random_policy(small_config(), temp_path("nopose.safetensors"), 4);
  const std::string msg = init_error_of([&] { PolicyWeights::load(p, c); });
  EXPECT_NE(msg.find("gendp.policy.encoder"), std::string::npos) << msg;
  std::filesystem::remove(p);
}

// Privileged twin state (PolicyConfig::privileged, a twin-only diagnostic): its floats follow
// the encoder features in the global condition, the chunk depends on them, a wrong length is
// bad input and a NaN non-finite input; the metadata names it, so neither file loads as the
// other.
TEST_F(PolicyRuntime, PrivilegedStateFollowsTheFeaturesAndIsChecked) {
  PolicyConfig c = small_config();
  EXPECT_EQ(c.privileged_dim(), 0);
  EXPECT_FALSE(c.architecture_metadata().count("gendp.policy.privileged"));
  c.privileged = PrivilegedState::kObjectYaw;
  EXPECT_EQ(c.privileged_dim(), 2);
  EXPECT_EQ(c.global_cond_dim(), c.n_obs_steps * c.encoder.feature_dim() + 2);
  EXPECT_EQ(c.architecture_metadata().at("gendp.policy.privileged"), "object_yaw");
  PrivilegedState parsed = PrivilegedState::kNone;
  EXPECT_TRUE(parse_privileged_state("object_yaw", parsed));
  EXPECT_EQ(parsed, PrivilegedState::kObjectYaw);
  EXPECT_FALSE(parse_privileged_state("object_pose", parsed));
  load(c);
  PolicyData data(*model_);
  const std::vector<float> yaw_a{1.0f, 0.0f}, yaw_b{0.0f, -1.0f};
  ASSERT_TRUE(policy_step(*model_, data, frames_, 3, serial_, yaw_a).ok());
  const auto features = static_cast<std::size_t>(c.n_obs_steps * c.encoder.feature_dim());
  EXPECT_EQ(data.global_cond()[features], 1.0f);
  EXPECT_EQ(data.global_cond()[features + 1], 0.0f);
  const std::vector<float> chunk_a(data.chunk().begin(), data.chunk().end());
  ASSERT_TRUE(policy_step(*model_, data, frames_, 3, serial_, yaw_b).ok());
  EXPECT_EQ(data.global_cond()[features + 1], -1.0f);
  EXPECT_FALSE(std::equal(chunk_a.begin(), chunk_a.end(), data.chunk().begin()));
  ASSERT_TRUE(policy_step(*model_, data, frames_, 3, serial_, yaw_a).ok());
  EXPECT_TRUE(std::equal(chunk_a.begin(), chunk_a.end(), data.chunk().begin()));

  EXPECT_EQ(policy_step(*model_, data, frames_, 3, serial_).code, StepCode::kBadInput);
  EXPECT_FALSE(data.has_action());
  const std::vector<float> three{1.0f, 0.0f, 0.0f};
  EXPECT_EQ(policy_step(*model_, data, frames_, 3, serial_, three).code, StepCode::kBadInput);
  const std::vector<float> nan{std::numeric_limits<float>::quiet_NaN(), 0.0f};
  EXPECT_EQ(policy_step(*model_, data, frames_, 3, serial_, nan).code, StepCode::kNonFiniteInput);
  EXPECT_FALSE(data.has_action());

  const std::string p =
      test::write_random_policy(small_config(), temp_path("plain.safetensors"), 4);
  std::string msg = init_error_of([&] { PolicyWeights::load(p, c); });
  EXPECT_NE(msg.find("gendp.policy.privileged"), std::string::npos) << msg;
  std::filesystem::remove(p);
  const std::string q = test::write_random_policy(c, temp_path("privileged.safetensors"), 4);
  msg = init_error_of([&] { PolicyWeights::load(q, small_config()); });
  EXPECT_NE(msg.find("gendp.policy.privileged"), std::string::npos) << msg;
  std::filesystem::remove(q);
}

// Object centres (PointEncoderConfig::object_centres): SA1's centres come from the object
// points only, so gripper points far from every object are neither centres nor neighbours:
// wherever they are, the feature is the same; with centres from all points, where the
// gripper is moves the feature. The metadata names the key.
TEST_F(PolicyRuntime, ObjectCentresIgnoreAGripperFarFromTheObjects) {
  PolicyConfig c = small_config();
  c.encoder.gripper_points = 100;
  c.encoder.object_centres = true;
  EXPECT_EQ(c.encoder.centre_points(), c.encoder.num_points - 100);
  EXPECT_EQ(c.architecture_metadata().at("gendp.policy.encoder.object_centres"), "true");
  EXPECT_FALSE(small_config().architecture_metadata().count("gendp.policy.encoder.object_centres"));
  auto feature_with_gripper_at = [&](const PolicyConfig& pc, float x) {
    load(pc);
    PolicyData data(*model_);
    const int n = pc.encoder.num_points;
    for (auto& f : frames_data_) {
      for (int i = n - 100; i < n; ++i) f[static_cast<std::size_t>(i)] = x;  // x of the block
    }
    EXPECT_TRUE(policy_step(*model_, data, frames_, 3, serial_).ok());
    return std::vector<float>(data.global_cond().begin(), data.global_cond().end());
  };
  EXPECT_EQ(feature_with_gripper_at(c, 10.0f), feature_with_gripper_at(c, 20.0f));
  PolicyConfig all = c;
  all.encoder.object_centres = false;
  EXPECT_NE(feature_with_gripper_at(all, 10.0f), feature_with_gripper_at(all, 20.0f));
  PolicyConfig none = small_config();
  none.encoder.object_centres = true;  // no gripper block to leave out
  EXPECT_NE(init_error_of([&] { none.validate(); }).find("encoder.object_centres"),
            std::string::npos);
}

// Part centroids (PointEncoderConfig::part_centroids): per semantic channel, the mean xyz of
// the object points weighted by how far the channel rises above the floor (times xyz_scale),
// then W / (W + 1); a channel nowhere above the floor gives zeros, and the gripper block
// counts for nothing however high its channels are. The metadata names the keys.
TEST_F(PolicyRuntime, PartCentroidsAreWhereTheChannelsRise) {
  const PolicyConfig c = two_part_config();
  const int S = c.encoder.semantic_channels();
  ASSERT_GE(S, 2);
  EXPECT_EQ(c.encoder.feature_dim(), c.encoder.out_dim + 4 * S);
  EXPECT_EQ(c.architecture_metadata().at("gendp.policy.encoder.part_centroids"), "true");
  EXPECT_EQ(c.architecture_metadata().at("gendp.policy.encoder.part_centroid_floor"), "0.5");
  EXPECT_FALSE(small_config().architecture_metadata().count("gendp.policy.encoder.part_centroids"));
  load(c);
  const int n = c.encoder.num_points;
  const auto at = [n](int channel, int i) { return static_cast<std::size_t>(channel * n + i); };
  for (auto& f : frames_data_) {
    for (int s = 0; s < S; ++s) {
      for (int i = 0; i < n; ++i) f[at(3 + s, i)] = 0.25f * static_cast<float>((i % 3) == 0);
    }
    f[at(3, 10)] = 0.9f;                                                 // weight 0.4
    f[at(3, 20)] = 0.7f;                                                 // weight 0.2
    for (int i = n - 100; i < n; ++i) f[at(3, i)] = f[at(4, i)] = 1.0f;  // the gripper block
  }
  PolicyData data(*model_);
  ASSERT_TRUE(policy_step(*model_, data, frames_, 3, serial_).ok());
  const auto dim = static_cast<std::size_t>(c.encoder.feature_dim());
  for (std::size_t f = 0; f < 2; ++f) {
    const float* parts = data.global_cond().data() + f * dim + c.encoder.out_dim;
    const auto& x = frames_data_[f];
    for (int d = 0; d < 3; ++d) {
      const double want = 20.0 * (0.4 * x[at(d, 10)] + 0.2 * x[at(d, 20)]) / 0.6;
      EXPECT_NEAR(parts[d], want, 1e-5) << "frame " << f << " axis " << d;
    }
    EXPECT_NEAR(parts[3], 0.6 / 1.6, 1e-6);
    for (int k = 4; k < 8; ++k) EXPECT_EQ(parts[k], 0.0f) << "channel 1 is nowhere above 0.5";
  }
  PolicyConfig xyz_only = small_config();
  xyz_only.encoder.in_channels = 3;
  xyz_only.encoder.part_centroids = true;
  EXPECT_NE(init_error_of([&] { xyz_only.validate(); }).find("encoder.part_centroids"),
            std::string::npos);
  PolicyConfig floor = c;
  floor.encoder.part_centroid_floor = 1.0f;
  EXPECT_NE(init_error_of([&] { floor.validate(); }).find("encoder.part_centroid_floor"),
            std::string::npos);
}

// Part direction (PointEncoderConfig::part_direction_from/_to): the unit xy vector from one
// channel's centroid to another's, after the part centroids; (0, 0) when either channel is
// nowhere above the floor. Asking for it without part centroids, from a channel to itself or
// from a channel the field does not have is an init error naming the keys.
TEST_F(PolicyRuntime, PartDirectionPointsFromOneCentroidToAnother) {
  PolicyConfig c = two_part_config();
  c.encoder.part_direction_from = 1;
  c.encoder.part_direction_to = 0;
  EXPECT_EQ(c.encoder.feature_dim(), c.encoder.out_dim + 4 * 2 + 2);
  EXPECT_EQ(c.architecture_metadata().at("gendp.policy.encoder.part_direction_from"), "1");
  EXPECT_EQ(c.architecture_metadata().at("gendp.policy.encoder.part_direction_to"), "0");
  EXPECT_FALSE(
      small_config().architecture_metadata().count("gendp.policy.encoder.part_direction_from"));
  load(c);
  const int n = c.encoder.num_points;
  const auto at = [n](int channel, int i) { return static_cast<std::size_t>(channel * n + i); };
  for (auto& f : frames_data_) {
    for (int s = 0; s < 2; ++s) {
      for (int i = 0; i < n; ++i) f[at(3 + s, i)] = 0.0f;
    }
    f[at(3, 10)] = 0.9f;  // channel 0 at point 10 alone
  }
  // Frame 0: channel 1 at point 30 alone, so the direction is point 30 -> point 10 in xy.
  frames_data_[0][at(4, 30)] = 0.8f;
  PolicyData data(*model_);
  ASSERT_TRUE(policy_step(*model_, data, frames_, 3, serial_).ok());
  const auto dim = static_cast<std::size_t>(c.encoder.feature_dim());
  const auto& x = frames_data_[0];
  const double dx = x[at(0, 10)] - x[at(0, 30)], dy = x[at(1, 10)] - x[at(1, 30)];
  ASSERT_GT(std::hypot(dx, dy), 1e-3) << "the test's two points must differ in xy";
  const float* dir0 = data.global_cond().data() + c.encoder.out_dim + 8;
  EXPECT_NEAR(dir0[0], dx / std::hypot(dx, dy), 1e-5);
  EXPECT_NEAR(dir0[1], dy / std::hypot(dx, dy), 1e-5);
  EXPECT_NEAR(std::hypot(dir0[0], dir0[1]), 1.0, 1e-5);
  // Frame 1: channel 1 nowhere above the floor.
  const float* dir1 = data.global_cond().data() + dim + c.encoder.out_dim + 8;
  EXPECT_EQ(dir1[0], 0.0f);
  EXPECT_EQ(dir1[1], 0.0f);

  PolicyConfig no_centroids = c;
  no_centroids.encoder.part_centroids = false;
  EXPECT_NE(init_error_of([&] { no_centroids.validate(); }).find("needs encoder.part_centroids"),
            std::string::npos);
  for (const auto& [from, to] : {std::pair{0, 0}, std::pair{2, 0}, std::pair{1, -1}}) {
    PolicyConfig bad = c;
    bad.encoder.part_direction_from = from;
    bad.encoder.part_direction_to = to;
    EXPECT_NE(init_error_of([&] { bad.validate(); }).find("encoder.part_direction_from"),
              std::string::npos)
        << from << " -> " << to;
  }
}

TEST_F(PolicyRuntime, NonFiniteObservationGivesAnErrorAndNoAction) {
  load(small_config());
  PolicyData data(*model_);
  ASSERT_TRUE(policy_step(*model_, data, frames_, 1, serial_).ok());
  for (float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    const float keep = frames_data_[1][777];
    frames_data_[1][777] = bad;  // a semantic channel of the newest frame
    const StepStatus s = policy_step(*model_, data, frames_, 1, serial_);
    EXPECT_EQ(s.code, StepCode::kNonFiniteInput);
    EXPECT_FALSE(data.has_action());
    frames_data_[1][777] = keep;
  }
  frames_data_[0][2] = std::numeric_limits<float>::quiet_NaN();  // an x coordinate
  EXPECT_EQ(policy_step(*model_, data, frames_, 1, serial_).code, StepCode::kNonFiniteInput);
  EXPECT_FALSE(data.has_action());
}

TEST_F(PolicyRuntime, WrongFrameCountIsBadInput) {
  load(small_config());
  PolicyData data(*model_);
  std::vector<const float*> one{frames_[0]};
  EXPECT_EQ(policy_step(*model_, data, one, 1, serial_).code, StepCode::kBadInput);
  std::vector<const float*> null{frames_[0], nullptr};
  EXPECT_EQ(policy_step(*model_, data, null, 1, serial_).code, StepCode::kBadInput);
  EXPECT_FALSE(data.has_action());
}

TEST_F(PolicyRuntime, PaddingModesDifferOnlyWhereNeighboursRunOut) {
  PolicyConfig c = small_config();
  c.encoder.sa1.nsample = 64;  // far more than the ~3 neighbours within 5 cm here
  load(c);
  PolicyData repeat(*model_);
  repeat.encode(frames_, serial_);
  const std::vector<float> a(repeat.global_cond().begin(), repeat.global_cond().end());
  PolicyConfig m = c;
  m.encoder.padding = kernels::BallQueryPadding::kMinusOne;
  test::write_random_policy(m, path_, 11);  // same seed: same weights
  auto model_m = PolicyModel::load(path_, m);
  std::filesystem::remove(path_);
  PolicyData minus(*model_m);
  minus.encode(frames_, serial_);
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) differs |= a[i] != minus.global_cond()[i];
  EXPECT_TRUE(differs);
}

TEST_F(PolicyRuntime, ArenaReportsEveryBuffer) {
  load(small_config());
  PolicyData data(*model_);
  const std::string report = data.arena().plan().report();
  for (const char* name :
       {"encoder0.grouped", "global_cond", "unet_work0", "unet_skip1", "action_chunk"}) {
    EXPECT_NE(report.find(name), std::string::npos) << name;
  }
  // Encoder and U-Net scratch share bytes (disjoint lifetimes).
  EXPECT_LT(data.arena().plan().scratch_high_water(), data.arena().plan().scratch_unshared_bytes());
}

}  // namespace
}  // namespace gendp
