#include "support/task_config.h"

#include "core/init_error.h"
#include "core/reference_descriptors.h"
#include "platform/policy_config_yaml.h"
#include "platform/yaml_overrides.h"

namespace gendp::tools {

namespace {

TaskConfig resolve(YAML::Node root, const std::string& source) {
  TaskConfig t;
  t.source = source;
  t.root = root;
  YAML::Emitter em;
  em << root;
  t.resolved_yaml = em.c_str();
  for (const auto& kv : root) {
    const std::string k = kv.first.Scalar();
    if (k != "task" && k != "field" && k != "robot" && k != "backbone" && k != "refs" &&
        k != "policy" && k != "train" && k != "eval" && k != "collect") {
      throw InitError(source + ": " + k +
                      ": unknown section (known: task, field, robot, backbone, refs, policy, "
                      "train, eval, collect)");
    }
  }
  if (!root["task"] || !root["task"].IsScalar()) {
    throw InitError(source + ": task: missing (hang_mug | insert_pencil)");
  }
  t.task = root["task"].Scalar();
  t.field = parse_field_config(root, source);
  const SemanticFieldConfig& f = t.field.pipeline.field;
  if (f.num_semantic > 0) {
    t.backbone = parse_backbone_config(root["backbone"], source);
    if (!root["refs"] || !root["refs"].IsScalar()) {
      throw InitError(source +
                      ": refs: missing (path to the (S, D) reference descriptors .npy; "
                      "gendp refs from-file makes one)");
    }
    t.refs = load_reference_descriptors(root["refs"].Scalar(), f.num_semantic, f.feature_dim).data;
  }
  if (!root["policy"]) throw InitError(source + ": policy: missing section");
  t.policy = parse_policy_config(root["policy"], source);
  if (t.policy.encoder.num_points != f.num_points) {
    throw InitError(source +
                    ": policy.encoder.num_points = " + std::to_string(t.policy.encoder.num_points) +
                    " but field.num_points = " + std::to_string(f.num_points));
  }
  if (t.policy.encoder.in_channels != f.output_channels()) {
    throw InitError(
        source + ": policy.encoder.in_channels = " + std::to_string(t.policy.encoder.in_channels) +
        " but the field has 3 + " + std::to_string(f.num_semantic) + " channels");
  }
  const PointEncoderConfig& pe = t.policy.encoder;
  if ((pe.pose_points > 0 || pe.object_centres) && pe.gripper_points != f.num_gripper_points) {
    throw InitError(source +
                    ": policy.encoder.gripper_points = " + std::to_string(pe.gripper_points) +
                    " but field.num_gripper_points = " + std::to_string(f.num_gripper_points) +
                    " (pose points and object centres need the field's gripper block)");
  }
  if (t.policy.arms != t.field.robot.arms) {
    throw InitError(source + ": policy.arms = " + std::to_string(t.policy.arms) +
                    " but robot.arms = " + std::to_string(t.field.robot.arms));
  }
  return t;
}

}  // namespace

TaskConfig load_task_config(const std::string& path, const std::vector<std::string>& overrides) {
  YAML::Node root = load_yaml_file(path);
  if (!root.IsMap()) throw InitError(path + ": expected a map of sections");
  apply_yaml_overrides(root, overrides, path);
  return resolve(root, path);
}

TaskConfig task_config_from_text(const std::string& yaml_text, const std::string& source,
                                 const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InitError(source + ": embedded task config: " + e.msg);
  }
  if (!root.IsMap()) throw InitError(source + ": embedded task config is not a map");
  apply_yaml_overrides(root, overrides, source);
  return resolve(root, source);
}

BackboneInstance TaskConfig::make_backbone() const {
  if (!backbone) return {};
  return tools::make_backbone(*backbone, field.pipeline.field, source);
}

std::string TaskConfig::backbone_key() const {
  if (!backbone) return "none";
  YAML::Emitter em;
  em << backbone->section;
  return em.c_str();
}

std::string TaskConfig::backbone_label() const {
  if (!backbone) return "none (xyz only)";
  if (backbone->kind == "twin-parts") return "twin-parts (simulated DINOv2 stand-in)";
  if (backbone->kind == "color-pool") return "color-pool (test)";
  return "dinov2";
}

std::map<std::string, std::string, std::less<>> TaskConfig::policy_metadata() const {
  return {{kTaskConfigMetadataKey, resolved_yaml}, {"gendp.backbone", backbone_label()}};
}

}  // namespace gendp::tools
