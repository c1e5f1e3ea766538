#include "platform/yaml_overrides.h"

#include <filesystem>

#include "core/init_error.h"

namespace gendp {

YAML::Node load_yaml_file(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw InitError("config '" + path + "': no such file");
  }
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw InitError("config '" + path + "': line " + std::to_string(e.mark.line + 1) + ": " +
                    e.msg);
  }
}

void apply_yaml_overrides(YAML::Node& root, const std::vector<std::string>& overrides,
                          const std::string& source_name) {
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InitError("override '" + o + "': expected key=value");
    }
    const std::string key = o.substr(0, eq), text = o.substr(eq + 1);
    YAML::Node value;
    try {
      value = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw InitError("override '" + o + "': value is not valid YAML: " + e.msg);
    }
    // Walk to the parent; every component must exist.
    std::vector<std::string> parts;
    for (std::size_t b = 0;;) {
      const auto dot = key.find('.', b);
      parts.push_back(key.substr(b, dot - b));
      if (dot == std::string::npos) break;
      b = dot + 1;
    }
    // yaml-cpp nodes are handles: reassigning one rebinds it, so walk with fresh handles.
    std::vector<YAML::Node> path{root};
    std::string prefix;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const YAML::Node& cur = path.back();
      prefix += (i ? "." : "") + parts[i];
      if (!cur.IsMap() || !cur[parts[i]]) {
        throw InitError("override '" + o + "': " + source_name + " has no key '" + prefix + "'");
      }
      path.push_back(cur[parts[i]]);
    }
    if (path.back().IsMap()) {
      throw InitError("override '" + o + "': '" + key + "' is a section, not a value");
    }
    path[path.size() - 2][parts.back()] = value;
  }
}

}  // namespace gendp
