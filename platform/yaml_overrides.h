#pragma once
// Command-line overrides of a YAML config: "--set train.steps=5000 --set field.num_points=1000".
// The value is parsed as YAML (so numbers, booleans, lists "[1, 2]" work); the dotted key
// must name an existing scalar or sequence in the document (a typo is an error, not a new
// key that nothing reads). Errors name the override and the missing key.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace gendp {

// Applies "a.b.c=value" to root in order. Throws InitError.
void apply_yaml_overrides(YAML::Node& root, const std::vector<std::string>& overrides,
                          const std::string& source_name);

// Loads a YAML file; InitError naming the file and line on a syntax error or a missing file.
YAML::Node load_yaml_file(const std::string& path);

}  // namespace gendp
