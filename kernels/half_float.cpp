#include "kernels/half_float.h"

#include <bit>
#include <cstring>

#if defined(__F16C__) && defined(__AVX__)
#include "kernels/simd.h"  // includes <immintrin.h> with GCC 12's AVX-512 warnings silenced
#define GENDP_HALF_FLOAT_F16C 1
#endif

namespace gendp::kernels {

static_assert(std::endian::native == std::endian::little,
              "weight files are little-endian; a big-endian host needs byte swaps here");

namespace {

std::uint16_t load_u16(const unsigned char* p) {
  std::uint16_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
void store_u16(unsigned char* p, std::uint16_t v) {
  std::memcpy(p, &v, sizeof v);
}

// Branch-free F16 -> F32 bits: the same result as f16_to_f32_scalar, written as selects so
// the compiler vectorises the loop.
std::uint32_t f16_bits_to_f32_bits_branchless(std::uint32_t h) {
  const std::uint32_t sign = (h & 0x8000u) << 16;
  const std::uint32_t em = h & 0x7fffu;
  const std::uint32_t normal = (em << 13) + 0x38000000u;
  const std::uint32_t infnan = (em << 13) | 0x7f800000u | (em > 0x7c00u ? 0x00400000u : 0u);
  // em < 0x400: a subnormal (or zero) half; em · 2^-24 is exact in float.
  const std::uint32_t sub = std::bit_cast<std::uint32_t>(static_cast<float>(em) * 0x1p-24f);
  const std::uint32_t mag = em >= 0x7c00u ? infnan : (em >= 0x0400u ? normal : sub);
  return sign | mag;
}

}  // namespace

float f16_to_f32_scalar(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t exp = (h >> 10) & 0x1fu;
  std::uint32_t mant = h & 0x3ffu;
  std::uint32_t bits;
  if (exp == 0) {
    if (mant == 0) {
      bits = sign;  // ±0
    } else {
      // Subnormal: mant · 2^-24. Normalise so the leading one becomes the implicit bit.
      int e = -14;
      while ((mant & 0x400u) == 0) {
        mant <<= 1;
        --e;
      }
      mant &= 0x3ffu;
      bits = sign | (static_cast<std::uint32_t>(e + 127) << 23) | (mant << 13);
    }
  } else if (exp == 0x1f) {
    bits = mant == 0 ? (sign | 0x7f800000u) : (sign | 0x7fc00000u | (mant << 13));
  } else {
    bits = sign | ((exp + 112u) << 23) | (mant << 13);
  }
  return std::bit_cast<float>(bits);
}

float bf16_to_f32_scalar(std::uint16_t b) {
  std::uint32_t bits = static_cast<std::uint32_t>(b) << 16;
  if ((bits & 0x7fffffffu) > 0x7f800000u) bits |= 0x00400000u;  // NaN: quiet it
  return std::bit_cast<float>(bits);
}

std::uint16_t f32_to_f16_scalar(float f) {
  std::uint32_t x = std::bit_cast<std::uint32_t>(f);
  const auto sign = static_cast<std::uint16_t>((x >> 16) & 0x8000u);
  x &= 0x7fffffffu;
  if (x > 0x7f800000u) {  // NaN: quiet, top payload bits kept
    return static_cast<std::uint16_t>(sign | 0x7e00u | ((x >> 13) & 0x3ffu));
  }
  if (x >= 0x477ff000u) return static_cast<std::uint16_t>(sign | 0x7c00u);  // >= 65520 -> inf
  if (x < 0x38800000u) {                // below 2^-14: an F16 subnormal or zero
    if (x <= 0x33000000u) return sign;  // <= 2^-25 (the tie rounds to even, 0)
    const std::uint32_t exp = x >> 23;  // 102 .. 112
    const std::uint32_t mant = (x & 0x7fffffu) | 0x800000u;
    const std::uint32_t shift = 126u - exp;  // 14 .. 24
    std::uint32_t r = mant >> shift;
    const std::uint32_t rem = mant & ((1u << shift) - 1u);
    const std::uint32_t half = 1u << (shift - 1u);
    if (rem > half || (rem == half && (r & 1u))) ++r;  // may carry into the smallest normal
    return static_cast<std::uint16_t>(sign | r);
  }
  const std::uint32_t rebiased = x - (112u << 23);
  std::uint32_t r = rebiased >> 13;
  const std::uint32_t rem = rebiased & 0x1fffu;
  if (rem > 0x1000u || (rem == 0x1000u && (r & 1u))) ++r;  // at most 0x7bff (checked above)
  return static_cast<std::uint16_t>(sign | r);
}

std::uint16_t f32_to_bf16_scalar(float f) {
  const std::uint32_t x = std::bit_cast<std::uint32_t>(f);
  if ((x & 0x7fffffffu) > 0x7f800000u) return static_cast<std::uint16_t>((x >> 16) | 0x0040u);
  // Round to nearest even; the largest finite magnitude carries into ±inf.
  return static_cast<std::uint16_t>((x + 0x7fffu + ((x >> 16) & 1u)) >> 16);
}

float f64_to_f32_scalar(double d) {
  const auto x = std::bit_cast<std::uint64_t>(d);
  const auto sign = static_cast<std::uint32_t>(x >> 32) & 0x80000000u;
  const auto exp = static_cast<int>((x >> 52) & 0x7ffu);
  const std::uint64_t mant = x & ((std::uint64_t{1} << 52) - 1u);
  if (exp == 0x7ff) {
    if (mant == 0) return std::bit_cast<float>(sign | 0x7f800000u);
    return std::bit_cast<float>(sign | 0x7fc00000u | static_cast<std::uint32_t>(mant >> 29));
  }
  if (exp == 0) return std::bit_cast<float>(sign);  // ±0 and F64 subnormals (< 2^-1022)
  const int e = exp - 1023;
  if (e > 127) return std::bit_cast<float>(sign | 0x7f800000u);
  const std::uint64_t m53 = mant | (std::uint64_t{1} << 52);
  if (e >= -126) {
    std::uint32_t r =
        (static_cast<std::uint32_t>(e + 127) << 23) | static_cast<std::uint32_t>(mant >> 29);
    const std::uint64_t rem = mant & ((std::uint64_t{1} << 29) - 1u);
    const std::uint64_t half = std::uint64_t{1} << 28;
    if (rem > half || (rem == half && (r & 1u))) ++r;  // may carry up to 0x7f800000 = inf
    return std::bit_cast<float>(sign | r);
  }
  // F32 subnormal: m53 · 2^(e - 52) in units of 2^-149.
  const int shift = -97 - e;                          // 30 .. for e = -127 ..
  if (shift > 53) return std::bit_cast<float>(sign);  // below 2^-150
  const std::uint64_t r = m53 >> shift;
  const std::uint64_t rem = m53 & ((std::uint64_t{1} << shift) - 1u);
  const std::uint64_t half = std::uint64_t{1} << (shift - 1);
  std::uint32_t out = static_cast<std::uint32_t>(r);
  if (rem > half || (rem == half && (out & 1u))) ++out;  // may carry into the smallest normal
  return std::bit_cast<float>(sign | out);
}

void f16_to_f32_ref(const void* src, float* dst, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(src);
  for (std::size_t i = 0; i < n; ++i) dst[i] = f16_to_f32_scalar(load_u16(p + 2 * i));
}

void f16_to_f32(const void* src, float* dst, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(src);
  std::size_t i = 0;
#ifdef GENDP_HALF_FLOAT_F16C
  for (; i + 8 <= n; i += 8) {
    const __m128i h = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 2 * i));
    _mm256_storeu_ps(dst + i, _mm256_cvtph_ps(h));
  }
#endif
  for (; i < n; ++i) {
    dst[i] = std::bit_cast<float>(f16_bits_to_f32_bits_branchless(load_u16(p + 2 * i)));
  }
}

void bf16_to_f32_ref(const void* src, float* dst, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(src);
  for (std::size_t i = 0; i < n; ++i) dst[i] = bf16_to_f32_scalar(load_u16(p + 2 * i));
}

void bf16_to_f32(const void* src, float* dst, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(src);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t bits = static_cast<std::uint32_t>(load_u16(p + 2 * i)) << 16;
    bits |= (bits & 0x7fffffffu) > 0x7f800000u ? 0x00400000u : 0u;
    dst[i] = std::bit_cast<float>(bits);
  }
}

void f64_to_f32(const void* src, float* dst, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(src);
  for (std::size_t i = 0; i < n; ++i) {
    double d;
    std::memcpy(&d, p + 8 * i, sizeof d);
    dst[i] = f64_to_f32_scalar(d);
  }
}

void f32_copy(const void* src, float* dst, std::size_t n) {
  if (n != 0) std::memcpy(dst, src, n * sizeof(float));
}

void f32_to_f16(const float* src, void* dst, std::size_t n) {
  auto* p = static_cast<unsigned char*>(dst);
  for (std::size_t i = 0; i < n; ++i) store_u16(p + 2 * i, f32_to_f16_scalar(src[i]));
}

void f32_to_bf16(const float* src, void* dst, std::size_t n) {
  auto* p = static_cast<unsigned char*>(dst);
  for (std::size_t i = 0; i < n; ++i) store_u16(p + 2 * i, f32_to_bf16_scalar(src[i]));
}

}  // namespace gendp::kernels
