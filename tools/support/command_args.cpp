#include "support/command_args.h"

#include <unistd.h>

#include <filesystem>
#include <stdexcept>

#include "core/init_error.h"

namespace gendp::tools {

void parse_shard(const std::string& s, std::int64_t& k, std::int64_t& n) {
  const auto slash = s.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument(s);
    k = std::stoll(s.substr(0, slash));
    n = std::stoll(s.substr(slash + 1));
  } catch (const std::exception&) {
    throw InitError("--shard must be k/n with 0 <= k < n, got '" + s + "'");
  }
  if (n < 1 || k < 0 || k >= n) {
    throw InitError("--shard must be k/n with 0 <= k < n, got '" + s + "'");
  }
}

void require_writable_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) {
    throw InitError("--out '" + dir + "': cannot create the output folder" +
                    (ec ? " (" + ec.message() + ")" : std::string()));
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw InitError("--out '" + dir + "': the output folder is not writable");
  }
}

}  // namespace gendp::tools
