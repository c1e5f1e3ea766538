#include "platform/policy_config_yaml.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "core/init_error.h"

namespace gendp {
namespace {

const std::filesystem::path kConfigs =
    std::filesystem::path(__FILE__).parent_path().parent_path() / "configs";

void expect_same(const PolicyConfig& a, const PolicyConfig& b) {
  EXPECT_EQ(a.architecture_metadata(), b.architecture_metadata());
  EXPECT_EQ(a.diffusion.sampler, b.diffusion.sampler);
  EXPECT_EQ(a.diffusion.num_inference_steps, b.diffusion.num_inference_steps);
  EXPECT_EQ(a.n_action_steps, b.n_action_steps);
}

TEST(PolicyConfigYaml, PresetFilesMatchThePresets) {
  PolicyConfig paper = PolicyConfig::paper();
  paper.threads = 2;
  expect_same(load_policy_config((kConfigs / "policy_paper.yaml").string()), paper);
  PolicyConfig cpu = PolicyConfig::cpu();
  cpu.threads = 2;
  const PolicyConfig loaded = load_policy_config((kConfigs / "policy_cpu.yaml").string());
  expect_same(loaded, cpu);
  EXPECT_EQ(loaded.threads, 2);
}

// The init error parsing this policy node gives, or "" when it parses.
std::string parse_error(const YAML::Node& policy) {
  try {
    parse_policy_config(policy, "edited.yaml");
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

std::string error_for(const std::function<void(YAML::Node&)>& edit) {
  YAML::Node root = YAML::LoadFile((kConfigs / "policy_cpu.yaml").string());
  YAML::Node policy = root["policy"];
  edit(policy);
  return parse_error(policy);
}

TEST(PolicyConfigYaml, ErrorsNameTheFileAndKey) {
  EXPECT_EQ(error_for([](YAML::Node&) {}), "");
  auto has = [](const std::string& msg, const std::string& part) {
    return msg.find(part) != std::string::npos;
  };
  std::string m = error_for([](YAML::Node& p) { p["unet"].remove("kernel_size"); });
  EXPECT_TRUE(has(m, "edited.yaml") && has(m, "policy.unet.kernel_size") && has(m, "missing")) << m;
  m = error_for([](YAML::Node& p) { p["encoder"]["sa1"]["radius"] = "wide"; });
  EXPECT_TRUE(has(m, "policy.encoder.sa1.radius")) << m;
  m = error_for([](YAML::Node& p) { p["unet"]["attention"] = true; });
  EXPECT_TRUE(has(m, "attention")) << m;
  m = error_for([](YAML::Node& p) { p["diffusion"]["sampler"] = "euler"; });
  EXPECT_TRUE(has(m, "policy.diffusion.sampler") && has(m, "euler")) << m;
  m = error_for([](YAML::Node& p) { p["encoder"]["ball_query_padding"] = "zeros"; });
  EXPECT_TRUE(has(m, "ball_query_padding")) << m;
  m = error_for([](YAML::Node& p) { p.remove("encoder"); });
  EXPECT_TRUE(has(m, "policy.encoder")) << m;
  m = error_for([](YAML::Node& p) { p["unet"]["n_groups"] = 7; });  // validate(), with the file
  EXPECT_TRUE(has(m, "edited.yaml") && has(m, "unet.n_groups")) << m;
  m = error_for([](YAML::Node& p) { p["encoder"]["sa3_mlp"] = "big"; });
  EXPECT_TRUE(has(m, "policy.encoder.sa3_mlp")) << m;
  m = error_for([](YAML::Node& p) { p["encoder"]["pose_points"] = 8; });  // no gripper_points
  EXPECT_TRUE(has(m, "edited.yaml") && has(m, "encoder.pose_points")) << m;
  m = error_for([](YAML::Node& p) { p["encoder"]["pose_points"] = "few"; });
  EXPECT_TRUE(has(m, "policy.encoder.pose_points")) << m;
  m = error_for([](YAML::Node& p) { p["privileged"] = "object_pose"; });
  EXPECT_TRUE(has(m, "policy.privileged") && has(m, "object_pose") && has(m, "object_yaw")) << m;
}

TEST(PolicyConfigYaml, ReadsThePrivilegedState) {
  YAML::Node root = YAML::LoadFile((kConfigs / "policy_cpu.yaml").string());
  EXPECT_EQ(parse_policy_config(root["policy"], "cpu.yaml").privileged, PrivilegedState::kNone);
  root["policy"]["privileged"] = "object_yaw";
  EXPECT_EQ(parse_policy_config(root["policy"], "edited.yaml").privileged,
            PrivilegedState::kObjectYaw);
  root["policy"].remove("privileged");  // optional: files written before the key still load
  EXPECT_EQ(parse_policy_config(root["policy"], "old.yaml").privileged, PrivilegedState::kNone);
}

TEST(PolicyConfigYaml, ReadsPartCentroids) {
  YAML::Node root = YAML::LoadFile((kConfigs / "policy_cpu.yaml").string());
  const PolicyConfig plain = parse_policy_config(root["policy"], "cpu.yaml");
  EXPECT_FALSE(plain.encoder.part_centroids);
  EXPECT_EQ(plain.encoder.part_centroid_floor, 0.5f);
  root["policy"]["encoder"]["part_centroids"] = true;
  root["policy"]["encoder"]["part_centroid_floor"] = 0.3;
  const PolicyConfig edited = parse_policy_config(root["policy"], "edited.yaml");
  EXPECT_TRUE(edited.encoder.part_centroids);
  EXPECT_FLOAT_EQ(edited.encoder.part_centroid_floor, 0.3f);
  root["policy"]["encoder"]["part_centroid_floor"] = -0.1;
  const std::string msg = parse_error(root["policy"]);
  EXPECT_NE(msg.find("encoder.part_centroid_floor"), std::string::npos)
      << "a negative part_centroid_floor: " << msg;
}

TEST(PolicyConfigYaml, ReadsThePartDirection) {
  YAML::Node root = YAML::LoadFile((kConfigs / "policy_cpu.yaml").string());
  EXPECT_FALSE(parse_policy_config(root["policy"], "cpu.yaml").encoder.part_direction());
  root["policy"]["encoder"]["in_channels"] = 6;
  root["policy"]["encoder"]["part_centroids"] = true;
  root["policy"]["encoder"]["part_direction_from"] = 1;
  root["policy"]["encoder"]["part_direction_to"] = 0;
  const PolicyConfig edited = parse_policy_config(root["policy"], "edited.yaml");
  EXPECT_EQ(edited.encoder.part_direction_from, 1);
  EXPECT_EQ(edited.encoder.part_direction_to, 0);
  root["policy"]["encoder"]["part_direction_to"] = 3;  // only channels 0-2
  const std::string msg = parse_error(root["policy"]);
  EXPECT_NE(msg.find("encoder.part_direction_to = 3"), std::string::npos)
      << "a part direction to a channel the field lacks: " << msg;
}

TEST(PolicyConfigYaml, ReadsObjectCentres) {
  YAML::Node root = YAML::LoadFile((kConfigs / "policy_cpu.yaml").string());
  EXPECT_FALSE(parse_policy_config(root["policy"], "cpu.yaml").encoder.object_centres);
  root["policy"]["encoder"]["gripper_points"] = 100;
  root["policy"]["encoder"]["object_centres"] = true;
  EXPECT_TRUE(parse_policy_config(root["policy"], "edited.yaml").encoder.object_centres);
  root["policy"]["encoder"]["gripper_points"] = 0;  // nothing to leave out: validate() says so
  const std::string msg = parse_error(root["policy"]);
  EXPECT_NE(msg.find("encoder.object_centres"), std::string::npos)
      << "object_centres without gripper points: " << msg;
}

TEST(PolicyConfigYaml, ReadsThePosePoints) {
  YAML::Node root = YAML::LoadFile((kConfigs / "policy_cpu.yaml").string());
  root["policy"]["encoder"]["gripper_points"] = 100;
  root["policy"]["encoder"]["pose_points"] = 8;
  const PolicyConfig c = parse_policy_config(root["policy"], "edited.yaml");
  EXPECT_EQ(c.encoder.gripper_points, 100);
  EXPECT_EQ(c.encoder.pose_points, 8);
  EXPECT_EQ(load_policy_config((kConfigs / "policy_cpu.yaml").string()).encoder.pose_points, 0);
}

}  // namespace
}  // namespace gendp
