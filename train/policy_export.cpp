#include "train/policy_export.h"

#include <map>
#include <vector>

#include "core/init_error.h"
#include "core/policy_weights.h"
#include "train/torch_view.h"

namespace gendp::train {

void export_policy(PolicyNet& net, const MinMaxNormalizer& actions, const std::string& path,
                   const std::map<std::string, std::string, std::less<>>& extra_metadata) {
  torch::NoGradGuard no_grad;
  std::map<std::string, std::vector<std::int64_t>> want;
  for (auto& s : policy_tensor_specs(net->config())) want[s.name] = s.shape;
  std::map<std::string, std::vector<float>> tensors;
  for (const auto& p : net->named_parameters()) {
    auto it = want.find(p.key());
    if (it == want.end()) {
      throw InitError("export '" + path + "': module parameter \"" + p.key() +
                      "\" is not in the policy weight layout");
    }
    const auto sizes = p.value().sizes();
    if (std::vector<std::int64_t>(sizes.begin(), sizes.end()) != it->second) {
      throw InitError("export '" + path + "': module parameter \"" + p.key() +
                      "\" has the wrong shape");
    }
    std::vector<float> v(static_cast<std::size_t>(p.value().numel()));
    copy_to_buffer(p.value(), v);
    tensors[p.key()] = std::move(v);
  }
  // Names any missing tensor.
  write_policy_weights(path, net->config(), actions, tensors, extra_metadata);
}

}  // namespace gendp::train
