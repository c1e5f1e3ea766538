#pragma once
// The SIMD width the optimised kernels are built for (xsimd's best architecture for the
// compile flags: AVX-512 / AVX2 / SSE on x86-64, NEON on aarch64).
#include <cstddef>

// GCC 12 reports false -Wmaybe-uninitialized warnings inside avx512fintrin.h (its
// _mm512_undefined_* idiom, GCC PR 105593, fixed in GCC 13) wherever AVX-512 intrinsics are
// inlined. The diagnostic state is looked up at the intrinsic's own line, so silencing it
// around the first inclusion of the intrinsics headers silences exactly those, nothing in
// our code. Include this header before Eigen or any other SIMD header.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ < 13 && defined(__x86_64__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif
#include <xsimd/xsimd.hpp>

namespace gendp::kernels {

using FloatBatch = xsimd::batch<float>;
inline constexpr std::size_t kFloatLanes = FloatBatch::size;

// e.g. "avx512bw", "avx2", "neon64".
const char* simd_arch_name();

// Correctly rounded float division. xsimd 8.1 divides float batches on NEON with a
// reciprocal estimate refined by Newton-Raphson (not IEEE-exact), which would break the
// bit-for-bit match with the scalar references on ARM; AArch64 has a real FDIV.
inline FloatBatch div_exact(const FloatBatch& a, const FloatBatch& b) {
#if defined(__aarch64__)
  return FloatBatch(vdivq_f32(a, b));
#else
  return a / b;
#endif
}

}  // namespace gendp::kernels
