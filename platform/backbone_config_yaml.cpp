#include "platform/backbone_config_yaml.h"

#include "core/init_error.h"
#include "platform/yaml_fields.h"
#include "platform/yaml_overrides.h"

namespace gendp {

BackboneSelection parse_backbone_config(const YAML::Node& backbone, const std::string& source) {
  if (!backbone || !backbone.IsMap()) {
    throw InitError(source +
                    ": backbone: expected a section (kind: dinov2 | twin-parts | "
                    "color-pool, ...)");
  }
  const YamlSection b(backbone, source, "backbone");
  BackboneSelection sel;
  sel.section = backbone;
  if (!b.has("kind")) b.fail("kind", "missing (dinov2 | twin-parts | color-pool)");
  b.get("kind", sel.kind);
  if (sel.kind != "dinov2" && sel.kind != "twin-parts" && sel.kind != "color-pool") {
    b.fail("kind", "expected one of dinov2, twin-parts, color-pool, got '" + sel.kind + "'");
  }
  b.get("threads", sel.threads);
  if (sel.threads < 1) b.fail("threads", "must be >= 1, got " + std::to_string(sel.threads));
  if (sel.kind != "dinov2") return sel;

  b.allow_only(
      {"kind", "model", "registers", "weights", "threads", "pos_interpolation", "round_to_u8"});
  Dinov2Config c;
  c.threads = sel.threads;
  std::string model;
  b.get("model", model);
  if (b.has("model") && !dinov2_size_from_name(model, c.size)) {
    b.fail("model", "expected one of small, base, large, giant, got '" + model + "'");
  }
  b.get("registers", c.registers);
  if (b.has("weights")) {
    b.get("weights", c.weights);
    if (c.weights.empty()) b.fail("weights", "empty path");
  }
  std::string interp;
  b.get("pos_interpolation", interp);
  if (interp == "bicubic") {
    c.pos_interpolation = PosEmbedInterpolation::kBicubic;
  } else if (interp == "bicubic-antialias") {
    c.pos_interpolation = PosEmbedInterpolation::kBicubicAntialias;
  } else if (interp == "bicubic-offset") {
    c.pos_interpolation = PosEmbedInterpolation::kBicubicOffset;
  } else if (b.has("pos_interpolation")) {
    b.fail("pos_interpolation",
           "expected one of bicubic, bicubic-antialias, bicubic-offset, got '" + interp + "'");
  }
  b.get("round_to_u8", c.round_resized_to_u8);
  try {
    c.validate();
  } catch (const InitError& e) {
    throw InitError(source + ": backbone: " + e.what());
  }
  sel.dinov2 = c;
  return sel;
}

BackboneSelection load_backbone_config(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  return parse_backbone_config(root["backbone"], path);
}

}  // namespace gendp
