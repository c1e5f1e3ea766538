#pragma once
// The privileged twin state of a recorded demonstration (core/policy_config.h,
// PrivilegedState; a twin-only diagnostic), for `gendp train` and `gendp replay` of a policy
// conditioned on it: recovered from the episode file's provenance by resetting the same task
// with the same seed (sim_bullet/privileged_state.h).
#include <string>
#include <vector>

#include "core/policy_config.h"

namespace gendp::tools {

// privileged_dim() floats for the episode file at `path` (none for kNone). InitError naming
// the file when it is not a twin demonstration, or when gendp was built without the twin.
std::vector<float> demo_privileged_state(PrivilegedState state, const std::string& path);

}  // namespace gendp::tools
