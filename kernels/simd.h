#pragma once
// The SIMD width the optimised kernels are built for (xsimd's best architecture for the
// compile flags: AVX-512 / AVX2 / SSE on x86-64, NEON on aarch64).
#include <cstddef>

#include <xsimd/xsimd.hpp>

namespace gendp::kernels {

using FloatBatch = xsimd::batch<float>;
inline constexpr std::size_t kFloatLanes = FloatBatch::size;

// e.g. "avx512bw", "avx2", "neon64".
const char* simd_arch_name();

}  // namespace gendp::kernels
