#pragma once
// Conversions between IEEE binary16 (F16), bfloat16 (BF16), binary64 (F64) and float32, as
// stored in weight files (safetensors is little-endian; so are x86-64 and aarch64).
//
// Decoding F16 -> F32 and BF16 -> F32 is exact (every value is representable): zeros keep
// their sign, F16 subnormals become normal floats (smallest 0x0001 = 2^-24), ±inf stays
// ±inf. A NaN stays a NaN of the same sign with its payload moved to the top mantissa bits
// and the quiet bit set (what x86 F16C and ARM FCVT do), so signalling NaNs come out quiet.
//
// Encoding F32 -> F16 / BF16 and F64 -> F32 rounds to nearest, ties to even. Values at or
// beyond the rounding midpoint above the largest finite value become ±inf (F16: >= 65520;
// F32 from F64: >= 2^128 - 2^103); values below half the smallest subnormal become ±0
// (F32 -> F16 produces F16 subnormals, F64 -> F32 produces F32 subnormals). NaN stays NaN
// (quiet, sign and top payload bits kept). None of these reads the FP environment: the
// results do not depend on the rounding mode, FTZ or DAZ.
//
// Bulk versions take the source as raw bytes of any alignment (tensor data inside a file
// buffer is not aligned) and write n floats. n == 0 is a no-op; src and dst must not
// overlap. `<op>_ref` is the scalar reference; `<op>` the optimised path (F16C on x86-64
// when the build enables it, otherwise a branch-free loop the compiler vectorises), bit
// identical to the reference for every input. Nothing here allocates or throws.
#include <cstddef>
#include <cstdint>

namespace gendp::kernels {

// Scalars (bit patterns in, bit patterns or floats out).
float f16_to_f32_scalar(std::uint16_t h);
float bf16_to_f32_scalar(std::uint16_t b);
std::uint16_t f32_to_f16_scalar(float f);
std::uint16_t f32_to_bf16_scalar(float f);
float f64_to_f32_scalar(double d);

// n little-endian binary16 values at src (any alignment) -> n floats.
void f16_to_f32_ref(const void* src, float* dst, std::size_t n);
void f16_to_f32(const void* src, float* dst, std::size_t n);

// n little-endian bfloat16 values at src (any alignment) -> n floats.
void bf16_to_f32_ref(const void* src, float* dst, std::size_t n);
void bf16_to_f32(const void* src, float* dst, std::size_t n);

// n little-endian doubles at src (any alignment) -> n floats (one scalar path: weight
// loading is init-time, and F64 weights are rare).
void f64_to_f32(const void* src, float* dst, std::size_t n);

// n little-endian floats at src (any alignment) -> n floats (a byte copy).
void f32_copy(const void* src, float* dst, std::size_t n);

// Encoders for writers and exporters: n floats -> n little-endian 16-bit values at dst
// (any alignment).
void f32_to_f16(const float* src, void* dst, std::size_t n);
void f32_to_bf16(const float* src, void* dst, std::size_t n);

}  // namespace gendp::kernels
