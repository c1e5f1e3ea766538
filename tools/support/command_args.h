#pragma once
// Argument checks several commands share (collect, eval, record).
#include <cstdint>
#include <string>

namespace gendp::tools {

// "k/n" with 0 <= k < n; InitError naming --shard otherwise.
void parse_shard(const std::string& s, std::int64_t& k, std::int64_t& n);
// Creates dir if needed; InitError naming --out if it cannot be created or written.
void require_writable_dir(const std::string& dir);

}  // namespace gendp::tools
