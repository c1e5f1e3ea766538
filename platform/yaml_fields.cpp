#include "platform/yaml_fields.h"

#include <cmath>

namespace gendp {

namespace {

// root[key] of an absent key is a "zombie" node that throws on most calls; map it to an
// empty node so an absent section simply keeps every default.
YAML::Node defined_or_empty(const YAML::Node& n) {
  return n.IsDefined() ? n : YAML::Node();
}

}  // namespace

YamlSection::YamlSection(YAML::Node node, std::string source, std::string prefix)
    : node_(defined_or_empty(node)), source_(std::move(source)), prefix_(std::move(prefix)) {
  if (node_ && !node_.IsMap() && !node_.IsNull()) {
    throw InitError(source_ + ": " + prefix_ + ": expected a section of key: value pairs");
  }
}

void YamlSection::fail(const std::string& key, const std::string& message) const {
  throw InitError(source_ + ": " + key_name(key) + ": " + message);
}

void YamlSection::allow_only(std::initializer_list<const char*> known) const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.Scalar();
    bool ok = false;
    for (const char* n : known) ok |= k == n;
    if (!ok) {
      std::string list;
      for (const char* n : known) list += (list.empty() ? "" : ", ") + std::string(n);
      fail(k, "unknown key (known: " + list + ")");
    }
  }
}

YamlSection YamlSection::section(const char* key) const {
  return YamlSection(has(key) ? node_[key] : YAML::Node(), source_, key_name(key));
}

template <class T>
void YamlSection::scalar(const char* key, T& value, const char* what) const {
  if (!has(key)) return;
  const YAML::Node n = node_[key];
  if (!n.IsScalar()) fail(key, std::string("expected ") + what);
  try {
    value = n.as<T>();
  } catch (const YAML::Exception&) {
    fail(key, std::string("expected ") + what + ", got '" + n.Scalar() + "'");
  }
}

void YamlSection::get(const char* key, bool& v) const {
  scalar(key, v, "true or false");
}
void YamlSection::get(const char* key, int& v) const {
  scalar(key, v, "an integer");
}
void YamlSection::get(const char* key, std::int64_t& v) const {
  scalar(key, v, "an integer");
}
void YamlSection::get(const char* key, std::uint64_t& v) const {
  scalar(key, v, "a non-negative integer");
}
void YamlSection::get(const char* key, std::string& v) const {
  scalar(key, v, "a string");
}
void YamlSection::get(const char* key, double& v) const {
  scalar(key, v, "a number");
  if (has(key) && !std::isfinite(v)) fail(key, "must be finite");
}
void YamlSection::get(const char* key, float& v) const {
  double d = v;
  get(key, d);
  v = static_cast<float>(d);
}

void YamlSection::get(const char* key, std::vector<std::string>& v) const {
  if (!has(key)) return;
  const YAML::Node n = node_[key];
  if (!n.IsSequence()) fail(key, "expected a list of strings");
  std::vector<std::string> out;
  for (const auto& e : n) {
    if (!e.IsScalar()) fail(key, "expected a list of strings");
    out.push_back(e.Scalar());
  }
  v = out;
}

void YamlSection::get(const char* key, std::vector<int>& v) const {
  if (!has(key)) return;
  const YAML::Node n = node_[key];
  if (!n.IsSequence()) fail(key, "expected a list of integers");
  std::vector<int> out;
  for (const auto& e : n) {
    try {
      out.push_back(e.as<int>());
    } catch (const YAML::Exception&) {
      fail(key, "expected a list of integers");
    }
  }
  v = out;
}

bool YamlSection::read_numbers(const char* key, std::size_t count, std::vector<double>& out) const {
  if (!has(key)) return false;
  const YAML::Node n = node_[key];
  if (!n.IsSequence() || n.size() != count) {
    fail(key, "expected a list of " + std::to_string(count) + " numbers");
  }
  for (const auto& e : n) {
    try {
      out.push_back(e.as<double>());
    } catch (const YAML::Exception&) {
      fail(key, "expected a list of " + std::to_string(count) + " numbers");
    }
    if (!std::isfinite(out.back())) fail(key, "must be finite");
  }
  return true;
}

}  // namespace gendp
