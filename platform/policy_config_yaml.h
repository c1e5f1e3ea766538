#pragma once
// PolicyConfig from YAML (configs/policy_paper.yaml, configs/policy_cpu.yaml): a `policy:`
// section in which every key is required (a policy's sizes must be stated, not defaulted),
// unknown keys are errors, and every value is type-checked; each InitError names the file
// and the dotted key, e.g. "configs/policy_cpu.yaml: policy.unet.kernel_size: missing".
// The result is validated (PolicyConfig::validate), its errors prefixed with the file.
#include <yaml-cpp/yaml.h>

#include <string>

#include "core/policy_config.h"

namespace gendp {

PolicyConfig parse_policy_config(const YAML::Node& policy_section, const std::string& source);
// Reads `path` and parses its `policy:` section.
PolicyConfig load_policy_config(const std::string& path);

}  // namespace gendp
