#pragma once
// Errors of the static runtime are raised at init only (bad config, arena too small,
// bad weights). The control step never throws.
#include <stdexcept>
#include <string>

namespace gendp {

class InitError : public std::runtime_error {
 public:
  explicit InitError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace gendp
