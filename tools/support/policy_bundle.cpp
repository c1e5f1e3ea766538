#include "support/policy_bundle.h"

#include "core/init_error.h"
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

}  // namespace gendp::tools
