#pragma once
// Carving 64-byte-aligned float blocks out of a caller's scratch span (the arena hands
// kernels one span; packing buffers inside it must stay aligned for the SIMD loads).
#include <cstddef>
#include <cstdint>

namespace gendp::kernels {

inline constexpr std::size_t kScratchAlignFloats = 64 / sizeof(float);

constexpr std::size_t round_up(std::size_t x, std::size_t m) {
  return (x + m - 1) / m * m;
}

// First 64-byte-aligned float at or after p.
inline float* align_up(float* p) {
  const auto addr = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t aligned = (addr + 63) & ~std::uintptr_t{63};
  return p + (aligned - addr) / sizeof(float);
}

}  // namespace gendp::kernels
