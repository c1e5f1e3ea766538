#include "platform/backbone_config_yaml.h"

#include <set>

#include "core/init_error.h"
#include "platform/yaml_overrides.h"

namespace gendp {

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& m) {
  throw InitError(source + ": backbone." + key + ": " + m);
}

template <class T>
T scalar(const YAML::Node& n, const std::string& source, const std::string& key, const char* what) {
  if (!n.IsScalar()) fail(source, key, std::string("expected ") + what);
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    fail(source, key, std::string("expected ") + what + ", got '" + n.Scalar() + "'");
  }
}

}  // namespace

BackboneSelection parse_backbone_config(const YAML::Node& backbone, const std::string& source) {
  if (!backbone || !backbone.IsMap()) {
    throw InitError(source +
                    ": backbone: expected a section (kind: dinov2 | twin-parts | "
                    "color-pool, ...)");
  }
  BackboneSelection sel;
  sel.section = backbone;
  if (!backbone["kind"]) fail(source, "kind", "missing (dinov2 | twin-parts | color-pool)");
  sel.kind = scalar<std::string>(backbone["kind"], source, "kind", "a string");
  if (sel.kind != "dinov2" && sel.kind != "twin-parts" && sel.kind != "color-pool") {
    fail(source, "kind", "expected one of dinov2, twin-parts, color-pool, got '" + sel.kind + "'");
  }
  if (backbone["threads"]) {
    sel.threads = scalar<int>(backbone["threads"], source, "threads", "an integer");
    if (sel.threads < 1)
      fail(source, "threads", "must be >= 1, got " + std::to_string(sel.threads));
  }
  if (sel.kind != "dinov2") return sel;

  static const std::set<std::string> kKeys = {
      "kind", "model", "registers", "weights", "threads", "pos_interpolation", "round_to_u8"};
  for (const auto& kv : backbone) {
    const std::string key = kv.first.as<std::string>();
    if (!kKeys.count(key)) {
      fail(source, key,
           "unknown key for kind dinov2 (model, registers, weights, threads, "
           "pos_interpolation, round_to_u8)");
    }
  }
  Dinov2Config c;
  c.threads = sel.threads;
  if (backbone["model"]) {
    const auto m = scalar<std::string>(backbone["model"], source, "model", "a string");
    if (!dinov2_size_from_name(m, c.size)) {
      fail(source, "model", "expected one of small, base, large, giant, got '" + m + "'");
    }
  }
  if (backbone["registers"]) {
    c.registers = scalar<bool>(backbone["registers"], source, "registers", "true or false");
  }
  if (backbone["weights"]) {
    c.weights = scalar<std::string>(backbone["weights"], source, "weights", "a path");
    if (c.weights.empty()) fail(source, "weights", "empty path");
  }
  if (backbone["pos_interpolation"]) {
    const auto p =
        scalar<std::string>(backbone["pos_interpolation"], source, "pos_interpolation", "a string");
    if (p == "bicubic") {
      c.pos_interpolation = PosEmbedInterpolation::kBicubic;
    } else if (p == "bicubic-antialias") {
      c.pos_interpolation = PosEmbedInterpolation::kBicubicAntialias;
    } else if (p == "bicubic-offset") {
      c.pos_interpolation = PosEmbedInterpolation::kBicubicOffset;
    } else {
      fail(source, "pos_interpolation",
           "expected one of bicubic, bicubic-antialias, bicubic-offset, got '" + p + "'");
    }
  }
  if (backbone["round_to_u8"]) {
    c.round_resized_to_u8 =
        scalar<bool>(backbone["round_to_u8"], source, "round_to_u8", "true or false");
  }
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
