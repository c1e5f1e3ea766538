// platform/backbone_config_yaml: the `backbone:` section into Dinov2Config; errors name the key.
#include "platform/backbone_config_yaml.h"

#include <gtest/gtest.h>

#include <string>

#include "core/init_error.h"

namespace gendp {
namespace {

BackboneSelection parse(const std::string& yaml) {
  return parse_backbone_config(YAML::Load(yaml)["backbone"], "cfg.yaml");
}

std::string error_of(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const InitError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(BackboneConfigYaml, ParsesDinov2Section) {
  const auto s = parse(
      "backbone:\n  kind: dinov2\n  model: large\n  registers: true\n  weights: /w/m.st\n"
      "  threads: 2\n  pos_interpolation: bicubic-offset\n  round_to_u8: false\n");
  EXPECT_EQ(s.kind, "dinov2");
  ASSERT_TRUE(s.dinov2.has_value());
  EXPECT_EQ(s.dinov2->size, Dinov2Size::kLarge);
  EXPECT_TRUE(s.dinov2->registers);
  EXPECT_EQ(s.dinov2->weights, "/w/m.st");
  EXPECT_EQ(s.dinov2->threads, 2);
  EXPECT_EQ(s.threads, 2);
  EXPECT_EQ(s.dinov2->interpolation(), PosEmbedInterpolation::kBicubicOffset);
  EXPECT_FALSE(s.dinov2->round_resized_to_u8);
}

TEST(BackboneConfigYaml, DefaultsAreViTSWithoutRegisters) {
  const auto s = parse("backbone:\n  kind: dinov2\n");
  ASSERT_TRUE(s.dinov2.has_value());
  EXPECT_EQ(s.dinov2->size, Dinov2Size::kSmall);
  EXPECT_FALSE(s.dinov2->registers);
  EXPECT_EQ(s.dinov2->weights_path(), "models/facebook/dinov2-small/model.safetensors");
  EXPECT_EQ(s.dinov2->threads, 1);
  EXPECT_TRUE(s.dinov2->round_resized_to_u8);
}

TEST(BackboneConfigYaml, OtherKindsKeepTheirSection) {
  const auto s = parse("backbone:\n  kind: twin-parts\n  threads: 3\n  dim: 384\n");
  EXPECT_EQ(s.kind, "twin-parts");
  EXPECT_FALSE(s.dinov2.has_value());
  EXPECT_EQ(s.threads, 3);
  EXPECT_EQ(s.section["dim"].as<int>(), 384);
}

TEST(BackboneConfigYaml, ErrorsNameTheKey) {
  EXPECT_NE(error_of("other: 1\n").find("cfg.yaml: backbone: expected a section"),
            std::string::npos);
  EXPECT_NE(error_of("backbone:\n  model: small\n").find("backbone.kind: missing"),
            std::string::npos);
  EXPECT_NE(error_of("backbone:\n  kind: resnet\n").find("backbone.kind: expected one of"),
            std::string::npos);
  EXPECT_NE(error_of("backbone:\n  kind: dinov2\n  model: huge\n")
                .find("cfg.yaml: backbone.model: expected one of small, base, large, giant, got "
                      "'huge'"),
            std::string::npos);
  EXPECT_NE(error_of("backbone:\n  kind: dinov2\n  registers: maybe\n")
                .find("backbone.registers: expected true or false, got 'maybe'"),
            std::string::npos);
  EXPECT_NE(error_of("backbone:\n  kind: dinov2\n  threads: 0\n").find("backbone.threads"),
            std::string::npos);
  EXPECT_NE(error_of("backbone:\n  kind: dinov2\n  threads: two\n").find("backbone.threads"),
            std::string::npos);
  EXPECT_NE(
      error_of("backbone:\n  kind: dinov2\n  weigths: x\n").find("backbone.weigths: unknown key"),
      std::string::npos);
  EXPECT_NE(error_of("backbone:\n  kind: dinov2\n  pos_interpolation: linear\n")
                .find("backbone.pos_interpolation"),
            std::string::npos);
  EXPECT_NE(error_of("backbone:\n  kind: dinov2\n  weights: [a, b]\n").find("backbone.weights"),
            std::string::npos);
}

}  // namespace
}  // namespace gendp
