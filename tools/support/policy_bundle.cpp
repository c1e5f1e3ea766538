#include "support/policy_bundle.h"

#include <filesystem>
#include <map>
#include <set>
#include <string>

#include "core/init_error.h"
#include "core/policy_weights.h"
#include "core/safetensors.h"

namespace gendp::tools {

PolicyBundle load_policy_bundle(const std::string& path, int threads,
                                const std::vector<std::string>& overrides) {
  PolicyBundle b;
  b.path = path;
  {
    const SafetensorsFile file = SafetensorsFile::read(path);
    const auto it = file.metadata().find(kTaskConfigMetadataKey);
    if (it == file.metadata().end()) {
      throw InitError("policy '" + path + "': no '" + std::string(kTaskConfigMetadataKey) +
                      "' metadata (not written by gendp train?)");
    }
    b.task =
        task_config_from_text(it->second, path + " [" + kTaskConfigMetadataKey + "]", overrides);
  }
  if (threads > 0) b.task.policy.threads = threads;
  b.model = PolicyModel::load(path, b.task.policy);
  return b;
}

std::size_t write_f16_bundle(const std::string& source, const std::string& out,
                             const std::vector<std::string>& overrides) {
  const PolicyBundle b = load_policy_bundle(source, 0, overrides);
  const PolicyConfig& c = b.model->config();
  std::map<std::string, std::vector<float>> tensors;
  for (const TensorSpec& s : policy_tensor_specs(c)) {
    const auto t = b.model->weights().tensor(s.name);
    tensors[s.name].assign(t.begin(), t.end());
  }
  std::map<std::string, std::string, std::less<>> extra;
  std::string source_label = std::filesystem::path(source).filename().string();
  {
    const SafetensorsFile file = SafetensorsFile::read(source);
    for (const auto& [key, value] : file.metadata()) {
      if (key.rfind("gendp.policy.", 0) == 0 || key.rfind("gendp.normalizer.", 0) == 0 ||
          key == "gendp.format")
        continue;
      extra[key] = value;
    }
    // The source's own weight dtype (a bundle may be bundled again, e.g. with other --set),
    // and what it was bundled from, so the chain back to the trained file stays visible.
    std::set<std::string> dtypes;
    for (const TensorSpec& s : policy_tensor_specs(c)) {
      if (const TensorInfo* t = file.find(s.name)) dtypes.insert(dtype_name(t->dtype));
    }
    std::string joined;
    for (const auto& d : dtypes) joined += (joined.empty() ? "" : "/") + d;
    source_label += " (" + joined + ")";
    if (const auto it = file.metadata().find("gendp.bundle.source"); it != file.metadata().end())
      source_label += ", bundled from " + it->second;
  }
  extra["gendp.bundle.source"] = source_label;
  if (!overrides.empty()) {
    extra[kTaskConfigMetadataKey] = b.task.resolved_yaml;
    std::string joined;
    for (const auto& o : overrides) joined += (joined.empty() ? "" : ", ") + o;
    extra["gendp.bundle.overrides"] = joined;
  }
  const auto dir = std::filesystem::path(out).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir);
  write_policy_weights(out, c, b.model->weights().action_normalizer(), tensors, extra, true);
  PolicyModel::load(out, c);  // what was written loads against the same config
  return b.model->weights().parameter_count();
}

}  // namespace gendp::tools
