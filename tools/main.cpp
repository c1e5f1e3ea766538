// gendp: the single command-line tool. Each subcommand is one tools/**/<name>_command.cpp;
// the registry that adds them is generated at configure time (tools/CMakeLists.txt).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

namespace gendp::tools {
void register_all_commands(CLI::App& app);
}

int main(int argc, char** argv) {
  CLI::App app{"gendp: 3D semantic fields for category-level generalizable diffusion policies"};
  app.require_subcommand(1);
  gendp::tools::register_all_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    // Commands run inside parse() (CLI11 callbacks): every InitError and file error lands
    // here with the message that names the file, key or tensor.
    std::fprintf(stderr, "gendp: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
