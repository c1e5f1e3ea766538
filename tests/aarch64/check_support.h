#pragma once
// Deterministic inputs and output hashes for the cross-platform checks. The standard
// library's distributions differ between implementations; these do not.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace gendp::check {

struct Lcg {
  std::uint64_t s;
  std::uint32_t next() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<std::uint32_t>(s >> 33);
  }
  // Exact binary fractions in [lo, lo + span).
  float uniform(float lo, float span) {
    return lo + span * static_cast<float>(next() % 65536) / 65536.0f;
  }
  std::vector<float> vec(std::size_t n) {  // in [-1, 1)
    std::vector<float> v(n);
    for (auto& x : v) x = uniform(-1.0f, 2.0f);
    return v;
  }
};

template <class T>
std::uint64_t fnv1a(const std::vector<T>& v) {
  std::uint64_t h = 1469598103934665603ull;
  const auto* p = reinterpret_cast<const unsigned char*>(v.data());
  for (std::size_t i = 0; i < v.size() * sizeof(T); ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace gendp::check
