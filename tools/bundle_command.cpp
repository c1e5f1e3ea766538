// gendp bundle --policy runs/<name>/policy.safetensors --out policies/<task>.safetensors
// The file to commit with the repository: every tensor in F16 (half the size; the runtime
// converts at load), the normaliser, the architecture and the task config metadata kept, so
// eval / deploy / make demo use it exactly like the trained file.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "core/init_error.h"
#include "core/policy_weights.h"
#include "core/safetensors.h"
#include "support/policy_bundle.h"

namespace gendp::tools {
namespace {

struct BundleArgs {
  std::string policy, out;
};

void run_bundle(const BundleArgs& a) {
  const PolicyBundle b = load_policy_bundle(a.policy);
  const PolicyConfig& c = b.model->config();
  std::map<std::string, std::vector<float>> tensors;
  for (const TensorSpec& s : policy_tensor_specs(c)) {
    const auto t = b.model->weights().tensor(s.name);
    tensors[s.name].assign(t.begin(), t.end());
  }
  std::map<std::string, std::string, std::less<>> extra;
  {
    const SafetensorsFile file = SafetensorsFile::read(a.policy);
    for (const auto& [key, value] : file.metadata()) {
      if (key.rfind("gendp.policy.", 0) == 0 || key.rfind("gendp.normalizer.", 0) == 0 ||
          key == "gendp.format")
        continue;
      extra[key] = value;
    }
  }
  extra["gendp.bundle.source"] = std::filesystem::path(a.policy).filename().string() + " (F32)";
  const auto dir = std::filesystem::path(a.out).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir);
  write_policy_weights(a.out, c, b.model->weights().action_normalizer(), tensors, extra, true);
  PolicyModel::load(a.out, c);  // what was written loads against the same config
  std::printf("wrote %s (F16, %zu parameters, %.1f MB; task config kept)\n", a.out.c_str(),
              b.model->weights().parameter_count(),
              static_cast<double>(std::filesystem::file_size(a.out)) / 1e6);
}

}  // namespace

void register_bundle_command(CLI::App& app) {
  auto a = std::make_shared<BundleArgs>();
  auto* cmd = app.add_subcommand(
      "bundle", "Write a trained policy as the F16 file committed with the repository");
  cmd->add_option("--policy", a->policy, "Weight file written by gendp train")->required();
  cmd->add_option("--out", a->out, "Output file, e.g. policies/hang_mug.safetensors")->required();
  cmd->callback([a] { run_bundle(*a); });
}

}  // namespace gendp::tools
