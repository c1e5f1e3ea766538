// gendp info: what this build is (version, SIMD architecture).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "kernels/simd.h"

namespace gendp::tools {

void register_info_command(CLI::App& app) {
  auto* info = app.add_subcommand("info", "Print the build: version, SIMD architecture, lanes");
  info->callback([] {
    std::printf("gendp %s\nsimd: %s (%zu float lanes)\n", GENDP_VERSION,
                gendp::kernels::simd_arch_name(), gendp::kernels::kFloatLanes);
  });
}

}  // namespace gendp::tools
