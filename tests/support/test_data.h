#pragma once
// Small test data helpers shared by the kernel tests.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/geometry.h"

namespace gendp::test {

// n floats uniform in [-1, 1).
inline std::vector<float> random_vector(std::size_t n, std::mt19937& rng) {
  std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
  std::vector<float> v(n);
  for (auto& x : v) x = dist(rng);
  return v;
}

inline std::vector<float> abs_of(const std::vector<float>& v) {
  std::vector<float> a(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) a[i] = std::fabs(v[i]);
  return a;
}

// A structure-of-arrays point cloud owning its storage.
struct Cloud {
  explicit Cloud(std::size_t n) : x(n), y(n), z(n) {}
  kernels::PointsView view() const {
    return {x.data(), y.data(), z.data(), static_cast<std::int64_t>(x.size())};
  }
  kernels::PointsSpan span() {
    return {x.data(), y.data(), z.data(), static_cast<std::int64_t>(x.size())};
  }
  std::vector<float> x, y, z;
};

// A 64-byte-aligned scratch block of at least `bytes`.
struct AlignedScratch {
  explicit AlignedScratch(std::size_t bytes) : storage(bytes + 64) {}
  void* get() {
    const auto p = reinterpret_cast<std::uintptr_t>(storage.data());
    return reinterpret_cast<void*>((p + 63) & ~std::uintptr_t{63});
  }
  std::vector<std::byte> storage;
};

}  // namespace gendp::test
