// gendp: the single command-line tool. Subcommands are added by the folders they drive.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "kernels/simd.h"

int main(int argc, char** argv) {
  CLI::App app{"gendp: 3D semantic fields for category-level generalizable diffusion policies"};
  app.require_subcommand(1);

  auto* info = app.add_subcommand("info", "Print the build: version, SIMD architecture, lanes");
  info->callback([] {
    std::printf("gendp %s\nsimd: %s (%zu float lanes)\n", GENDP_VERSION,
                gendp::kernels::simd_arch_name(), gendp::kernels::kFloatLanes);
  });

  CLI11_PARSE(app, argc, argv);
  return 0;
}
