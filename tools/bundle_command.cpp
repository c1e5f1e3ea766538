// gendp bundle --policy runs/<name>/policy.safetensors --out policies/<task>.safetensors
// The file to commit with the repository: every tensor in F16 (half the size; the runtime
// converts at load), the normaliser, the architecture and the task config metadata kept, so
// eval / deploy / make demo use it exactly like the trained file. --set changes inference-time
// keys of the kept task config (e.g. the sampler the twin evaluation uses), as eval's --set
// does for one run; keys the weights depend on fail to load.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "support/policy_bundle.h"

namespace gendp::tools {
namespace {

struct BundleArgs {
  std::string policy, out;
  std::vector<std::string> overrides;
};

void run_bundle(const BundleArgs& a) {
  const std::size_t params = write_f16_bundle(a.policy, a.out, a.overrides);
  std::printf("wrote %s (F16, %zu parameters, %.1f MB; task config kept%s)\n", a.out.c_str(),
              params, static_cast<double>(std::filesystem::file_size(a.out)) / 1e6,
              a.overrides.empty() ? "" : ", with the overrides");
}

}  // namespace

void register_bundle_command(CLI::App& app) {
  auto a = std::make_shared<BundleArgs>();
  auto* cmd = app.add_subcommand(
      "bundle", "Write a trained policy as the F16 file committed with the repository");
  cmd->add_option("--policy", a->policy, "Weight file written by gendp train")->required();
  cmd->add_option("--out", a->out, "Output file, e.g. policies/hang_mug.safetensors")->required();
  cmd->add_option("--set", a->overrides,
                  "key=value override of the kept task config, for inference-time keys (e.g. "
                  "policy.diffusion.sampler=ddpm, policy.diffusion.num_inference_steps=100)");
  cmd->callback([a] { run_bundle(*a); });
}

}  // namespace gendp::tools
