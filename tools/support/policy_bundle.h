#pragma once
// A trained policy file with everything it was trained with: `gendp train` stores the
// resolved task YAML in the weight file's metadata (kTaskConfigMetadataKey), so eval and
// deploy rebuild the same field pipeline, backbone and reference descriptors from the file
// alone, then load the runtime model against the policy section.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "core/policy.h"
#include "support/task_config.h"

namespace gendp::tools {

struct PolicyBundle {
  std::string path;
  TaskConfig task;
  std::unique_ptr<const PolicyModel> model;
  // The twin camera rig of its demonstrations (support/demo_camera_rig.h); "" = not recorded.
  std::string camera_rig;
};

// InitError naming the file: unreadable, no task config in the metadata, or weights that do
// not match it. `threads` > 0 replaces policy.threads. `overrides` (key=value, as train's
// --set) change the embedded task config before it is resolved and validated: inference-time
// keys such as policy.n_action_steps (rows of each chunk run before the next sample),
// policy.diffusion.sampler or policy.diffusion.num_inference_steps (weights that no longer
// match are an InitError).
PolicyBundle load_policy_bundle(const std::string& path, int threads = 0,
                                const std::vector<std::string>& overrides = {});

// `gendp bundle`: writes the policy file at `source` as the F16 file committed with the
// repository at `out` (every tensor in F16, the normaliser, the architecture and the other
// metadata kept). `overrides` change inference-time keys of the kept task config, as eval's
// --set does for one run; the file then carries the changed config and the list under
// "gendp.bundle.overrides". Returns the parameter count. InitError as load_policy_bundle;
// what was written is loaded back against the same config before returning.
std::size_t write_f16_bundle(const std::string& source, const std::string& out,
                             const std::vector<std::string>& overrides = {});

}  // namespace gendp::tools
