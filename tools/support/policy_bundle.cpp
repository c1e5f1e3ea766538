#include "support/policy_bundle.h"

#include <filesystem>
#include <map>
#include <set>
#include <string>

#include "core/init_error.h"
#include "core/policy_weights.h"
#include "core/safetensors.h"
#include "support/demo_camera_rig.h"

namespace gendp::tools {
namespace {

template <typename Range>
std::string join(const Range& items, const char* separator) {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out.append(separator);
    out.append(item);
  }
  return out;
}

}  // namespace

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
    if (const auto rig = file.metadata().find(kCameraRigMetadataKey); rig != file.metadata().end())
      b.camera_rig = rig->second;
  }
  if (threads > 0) b.task.policy.threads = threads;
  b.model = PolicyModel::load(path, b.task.policy);
  return b;
}

std::size_t write_f16_bundle(const std::string& source, const std::string& out,
                             const std::vector<std::string>& overrides) {
  const PolicyBundle b = load_policy_bundle(source, 0, overrides);
  const PolicyConfig& c = b.model->config();
  const SafetensorsFile file = SafetensorsFile::read(source);
  std::map<std::string, std::vector<float>> tensors;
  std::set<std::string> source_dtypes;  // a bundle may be bundled again (other --set)
  for (const TensorSpec& s : policy_tensor_specs(c)) {
    const auto t = b.model->weights().tensor(s.name);
    tensors[s.name].assign(t.begin(), t.end());
    if (const TensorInfo* info = file.find(s.name)) source_dtypes.insert(dtype_name(info->dtype));
  }
  std::map<std::string, std::string, std::less<>> extra;
  for (const auto& [key, value] : file.metadata()) {
    if (key.rfind("gendp.policy.", 0) == 0 || key.rfind("gendp.normalizer.", 0) == 0 ||
        key == "gendp.format")
      continue;
    extra[key] = value;
  }
  // The source's own weight dtype and what it was bundled from, so the chain back to the
  // trained file stays visible.
  std::string source_label =
      std::filesystem::path(source).filename().string() + " (" + join(source_dtypes, "/") + ")";
  if (const auto it = file.metadata().find("gendp.bundle.source"); it != file.metadata().end())
    source_label += ", bundled from " + it->second;
  extra["gendp.bundle.source"] = source_label;
  if (!overrides.empty()) {
    extra[kTaskConfigMetadataKey] = b.task.resolved_yaml;
    extra["gendp.bundle.overrides"] = join(overrides, ", ");
  }
  const auto dir = std::filesystem::path(out).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir);
  write_policy_weights(out, c, b.model->weights().action_normalizer(), tensors, extra, true);
  PolicyModel::load(out, c);  // what was written loads against the same config
  return b.model->weights().parameter_count();
}

}  // namespace gendp::tools
