#pragma once
// A task config file (configs/<task>.yaml) resolved once for a command: the YAML after
// --set overrides, the observation pipeline (field:, robot:), the backbone (backbone:), the
// reference descriptors (refs: path to an (S, D) float32 .npy), the policy (policy:) checked
// against the field (N and 3 + S), and the task name (task:). Every error names the file and
// the key.
#include <map>
#include <string>
#include <vector>

#include "core/policy_config.h"
#include "platform/backbone_config_yaml.h"
#include "platform/field_config_yaml.h"
#include "support/backbone_factory.h"

namespace gendp::tools {

struct TaskConfig {
  std::string source;         // the file
  YAML::Node root;            // after overrides
  std::string resolved_yaml;  // root emitted (written to run folders and weight files)
  std::string task;           // "hang_mug", "insert_pencil"
  FieldSelection field;
  std::optional<BackboneSelection> backbone;  // absent when the field has no semantics
  std::vector<float> refs;                    // S x D
  PolicyConfig policy;

  BackboneInstance make_backbone() const;
  std::string backbone_key() const;    // cache key part ("none" without semantics)
  std::string backbone_label() const;  // for results: the backbone's name
  // Weight-file metadata that lets eval/deploy rebuild the observation side.
  std::map<std::string, std::string, std::less<>> policy_metadata() const;
};

TaskConfig load_task_config(const std::string& path, const std::vector<std::string>& overrides);
// From weight-file metadata written by policy_metadata() (the exact config of training).
TaskConfig task_config_from_text(const std::string& yaml_text, const std::string& source,
                                 const std::vector<std::string>& overrides = {});

inline constexpr const char* kTaskConfigMetadataKey = "gendp.task_config";

}  // namespace gendp::tools
