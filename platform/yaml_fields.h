#pragma once
// Strict reading of one YAML section into a config struct: every key is checked against
// the list the reader knows (a typo is an error, not a silently ignored setting), every
// value's type is checked, and every message names the source file and the dotted key:
//   "configs/hang_mug.yaml: field.voxel_size: expected a number, got 'two'".
#include <yaml-cpp/yaml.h>

#include <array>
#include <initializer_list>
#include <string>
#include <vector>

#include "core/init_error.h"

namespace gendp {

class YamlSection {
 public:
  // `node` may be undefined (absent section: every get() keeps its default).
  YamlSection(YAML::Node node, std::string source, std::string prefix);

  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  // InitError for a key not in `known`, listing the known ones.
  void allow_only(std::initializer_list<const char*> known) const;
  bool has(const char* key) const { return node_.IsMap() && node_[key]; }
  YamlSection section(const char* key) const;
  const YAML::Node& node() const { return node_; }
  std::string key_name(const std::string& key) const { return prefix_ + "." + key; }

  // Each leaves `value` unchanged when the key is absent.
  void get(const char* key, bool& value) const;
  void get(const char* key, int& value) const;
  void get(const char* key, std::int64_t& value) const;
  void get(const char* key, std::uint64_t& value) const;
  void get(const char* key, float& value) const;
  void get(const char* key, double& value) const;
  void get(const char* key, std::string& value) const;
  void get(const char* key, std::vector<std::string>& value) const;
  void get(const char* key, std::vector<int>& value) const;
  template <class T, std::size_t N>
  void get(const char* key, std::array<T, N>& value) const {
    std::vector<double> v;
    if (!read_numbers(key, N, v)) return;
    for (std::size_t i = 0; i < N; ++i) value[i] = static_cast<T>(v[i]);
  }

 private:
  bool read_numbers(const char* key, std::size_t n, std::vector<double>& out) const;
  template <class T>
  void scalar(const char* key, T& value, const char* what) const;

  YAML::Node node_;
  std::string source_, prefix_;
};

}  // namespace gendp
