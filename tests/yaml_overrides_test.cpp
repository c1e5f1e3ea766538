#include "platform/yaml_overrides.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/init_error.h"

namespace gendp {
namespace {

std::string error_of(YAML::Node& n, const std::string& o) {
  try {
    apply_yaml_overrides(n, {o}, "cfg.yaml");
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

TEST(YamlOverrides, SetsNestedScalarsAndLists) {
  YAML::Node n = YAML::Load("train: {steps: 10, lr: 0.1}\nfield: {dims: [1, 2]}\nname: a");
  apply_yaml_overrides(n, {"train.steps=5000", "field.dims=[3, 4, 5]", "name=b"}, "cfg.yaml");
  EXPECT_EQ(n["train"]["steps"].as<int>(), 5000);
  EXPECT_DOUBLE_EQ(n["train"]["lr"].as<double>(), 0.1);
  EXPECT_EQ(n["field"]["dims"].size(), 3u);
  EXPECT_EQ(n["name"].as<std::string>(), "b");
}

TEST(YamlOverrides, UnknownKeysAndBadSyntaxAreNamed) {
  YAML::Node n = YAML::Load("train: {steps: 10}");
  EXPECT_NE(error_of(n, "train.stepz=3").find("no key 'train.stepz'"), std::string::npos)
      << error_of(n, "train.stepz=3");
  EXPECT_NE(error_of(n, "trian.steps=3").find("no key 'trian'"), std::string::npos);
  EXPECT_NE(error_of(n, "train=3").find("is a section"), std::string::npos);
  EXPECT_NE(error_of(n, "steps").find("expected key=value"), std::string::npos);
  EXPECT_NE(error_of(n, "train.steps=[1,").find("not valid YAML"), std::string::npos);
  EXPECT_EQ(n["train"]["steps"].as<int>(), 10);  // nothing applied
}

TEST(YamlOverrides, LoadFileNamesFileAndLine) {
  const auto p = std::filesystem::temp_directory_path() / "gendp_bad.yaml";
  {
    std::ofstream o(p);
    o << "a: 1\nb: [1, 2\nc: 3\n";
  }
  try {
    load_yaml_file(p.string());
    FAIL();
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("gendp_bad.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("line"), std::string::npos);
  }
  EXPECT_THROW(load_yaml_file("/nonexistent/x.yaml"), InitError);
}

}  // namespace
}  // namespace gendp
