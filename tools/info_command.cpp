// gendp info: what this build is (version, SIMD architecture).
// gendp info --episodes DIR: how each demonstration in DIR was made (the episode files'
// `gendp_provenance`, platform/episode_file.h), then a count per twin / oracle revision, so a
// folder that mixes demonstrations from different twins or oracles is seen before training.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "kernels/simd.h"
#include "platform/episode_file.h"

namespace gendp::tools {
namespace {

// The revisions part of a provenance ("twin revision 2, oracle revision 2"), or what an older
// file without one stands for.
std::string revisions_of(const std::string& provenance) {
  if (provenance.empty()) return "not recorded (written before 2026-12-15: oracle revision 1)";
  const std::size_t at = provenance.find("twin revision");
  return at == std::string::npos ? "no revisions in the provenance" : provenance.substr(at);
}

void print_episodes(const std::string& dir) {
  std::map<std::string, int> per_revision;
  const auto files = list_episode_files(dir);  // InitError naming dir if it has none
  for (const std::string& f : files) {
    const std::string p = read_episode_provenance(f);
    std::printf("%s  %s\n", std::filesystem::path(f).filename().c_str(),
                p.empty() ? "(no provenance)" : p.c_str());
    ++per_revision[revisions_of(p)];
  }
  std::printf("%zu episodes in %s:\n", files.size(), dir.c_str());
  for (const auto& [rev, n] : per_revision) std::printf("  %4d  %s\n", n, rev.c_str());
}

}  // namespace

void register_info_command(CLI::App& app) {
  auto* info = app.add_subcommand(
      "info",
      "Print the build (version, SIMD architecture, lanes), or with --episodes how a "
      "folder's demonstrations were made");
  auto* episodes = info->add_option("--episodes",
                                    "a folder of episode_<k>.hdf5 files: print "
                                    "each one's provenance and a count per "
                                    "twin / oracle revision");
  info->callback([episodes] {
    if (episodes->count() > 0) return print_episodes(episodes->as<std::string>());
    std::printf("gendp %s\nsimd: %s (%zu float lanes)\n", GENDP_VERSION,
                gendp::kernels::simd_arch_name(), gendp::kernels::kFloatLanes);
  });
}

}  // namespace gendp::tools
