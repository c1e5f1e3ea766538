#pragma once
// Philox4x32-10 counter-based random numbers (Salmon, Moraes, Dror, Shaw, "Parallel random
// numbers: as easy as 1, 2, 3", SC 2011), and standard-normal floats from it.
//
// The bijection: 10 rounds of
//   (hi0, lo0) = 0xD2511F53 * c0,  (hi1, lo1) = 0xCD9E8D57 * c2   (32x32 -> 64-bit products)
//   c = {hi1 ^ c1 ^ k0, lo1, hi0 ^ c3 ^ k1, lo0}
// with the key bumped by the Weyl constants (k0 += 0x9E3779B9, k1 += 0xBB67AE85) between
// rounds. It matches Random123's philox4x32 (R = 10) known-answer vectors.
//
// Streams. A 64-bit seed is the key {seed lo, seed hi}; a 64-bit stream id (e.g. the
// diffusion step) and a 64-bit block index form the counter
//   {block lo, block hi, stream lo, stream hi}.
// Element e (a uint32 or a normal) of (seed, stream) lives in block e / 4, word e % 4, so
// any element is a pure function of (seed, stream, e): the noise for step t does not depend
// on how many numbers were drawn before or in which order. Element indexes wrap mod 2^64.
//
// Normals (Box-Muller, float). Block words (w0, w1) give normals e = 4b, 4b + 1 and
// (w2, w3) give 4b + 2, 4b + 3:
//   u = ((w_even >> 8) + 1) * 2^-24   in (0, 1]  (never 0: the log is finite)
//   k = w_odd >> 8                    angle = 2 pi k / 2^24 in [0, 2 pi)
//   r = sqrt(max(-2 ln u, 0));        z_even = r cos(angle), z_odd = r sin(angle)
// ln, cos and sin are NOT the libm functions (which differ across libms and versions): ln
// is Cephes' logf polynomial on a bit-exact mantissa/exponent split, the angle is reduced
// exactly in integers to the nearest quarter turn q plus a in [-pi/4, pi/4), and sin/cos
// of a are Cephes' sinf/cosf polynomials. Only IEEE-754 binary32 +, -, *, sqrt and exact
// integer->float conversions are used. (The SIMD path does its sqrt in scalar: xsimd 8's
// NEON float sqrt and division are Newton-Raphson approximations, not IEEE.)
//
// What is bit-exact:
//  - philox4x32_10 and philox_uint32: on every platform and compiler (integer only).
//  - philox_normal_ref vs philox_normal (SIMD): bit-identical, and identical on every
//    IEEE-754 platform (x86-64 SSE/AVX, aarch64 NEON), PROVIDED the compiler evaluates
//    float in float (FLT_EVAL_METHOD == 0; not x87) and does not fuse a*b+c into FMA
//    (-ffp-contract=off). With FMA contraction the last bits may differ by compiler/target.
//  - Accuracy (not exactness) vs. Box-Muller in double with libm on the same words: within
//    2e-6 absolute (3.1e-7 measured over 4096 normals, tests/philox_test.cpp). u has 2^24
//    levels, so |z| <= sqrt(2 * 24 ln 2) = 5.77 (the tails beyond, a probability of ~8e-9,
//    are cut), and the angle has 2^24 levels.
//
// Edge cases: empty output spans are no-ops. No heap, no global state; all functions are
// pure.
#include <array>
#include <cstdint>
#include <span>

namespace gendp::kernels {

using Philox4x32Counter = std::array<std::uint32_t, 4>;
using Philox4x32Key = std::array<std::uint32_t, 2>;

inline constexpr std::uint32_t kPhiloxM0 = 0xD2511F53u;
inline constexpr std::uint32_t kPhiloxM1 = 0xCD9E8D57u;
inline constexpr std::uint32_t kPhiloxW0 = 0x9E3779B9u;
inline constexpr std::uint32_t kPhiloxW1 = 0xBB67AE85u;

// The Philox4x32-10 bijection of one counter under one key.
Philox4x32Counter philox4x32_10(Philox4x32Counter counter, Philox4x32Key key);

// The counter and key of block `block` of (seed, stream), as described above.
Philox4x32Counter philox_counter(std::uint64_t stream, std::uint64_t block);
Philox4x32Key philox_key(std::uint64_t seed);

// out[i] = uint32 element (offset + i) of (seed, stream).
void philox_uint32(std::uint64_t seed, std::uint64_t stream, std::uint64_t offset,
                   std::span<std::uint32_t> out);

// out[i] = standard-normal element (offset + i) of (seed, stream). Scalar reference.
void philox_normal_ref(std::uint64_t seed, std::uint64_t stream, std::uint64_t offset,
                       std::span<float> out);
// Same values bit for bit; Box-Muller in FloatBatch lanes.
void philox_normal(std::uint64_t seed, std::uint64_t stream, std::uint64_t offset,
                   std::span<float> out);

}  // namespace gendp::kernels
