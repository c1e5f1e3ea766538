#pragma once
// PolicyNet state dict -> the runtime's weight file (core/policy_weights.h): every named
// parameter under its own name, the config's architecture and the action normaliser in the
// metadata. InitError naming the tensor if the module's names or shapes differ from
// policy_tensor_specs(config) (they cannot drift apart silently).
#include <map>
#include <string>

#include "core/normalizer.h"
#include "train/policy_model.h"

namespace gendp::train {

// extra_metadata: carried along (e.g. "gendp.task_config"); reserved keys are an error.
void export_policy(PolicyNet& net, const MinMaxNormalizer& actions, const std::string& path,
                   const std::map<std::string, std::string, std::less<>>& extra_metadata = {});

}  // namespace gendp::train
