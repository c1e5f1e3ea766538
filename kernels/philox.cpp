#include "kernels/philox.h"

#include <bit>
#include <cmath>
#include <cstddef>
#include <numbers>

#include "kernels/simd.h"

namespace gendp::kernels {
namespace {

// Cephes logf / sinf / cosf constants (single precision).
constexpr float kSqrtHalf = 0.707106781186547524f;
constexpr float kLogP0 = 7.0376836292e-2f;
constexpr float kLogP1 = -1.1514610310e-1f;
constexpr float kLogP2 = 1.1676998740e-1f;
constexpr float kLogP3 = -1.2420140846e-1f;
constexpr float kLogP4 = 1.4249322787e-1f;
constexpr float kLogP5 = -1.6668057665e-1f;
constexpr float kLogP6 = 2.0000714765e-1f;
constexpr float kLogP7 = -2.4999993993e-1f;
constexpr float kLogP8 = 3.3333331174e-1f;
constexpr float kLn2Hi = 0.693359375f;
constexpr float kLn2Lo = -2.12194440e-4f;
constexpr float kSinP0 = -1.9515295891e-4f;
constexpr float kSinP1 = 8.3321608736e-3f;
constexpr float kSinP2 = -1.6666654611e-1f;
constexpr float kCosP0 = 2.443315711809948e-5f;
constexpr float kCosP1 = -1.388731625493765e-3f;
constexpr float kCosP2 = 4.166664568298827e-2f;
// 2 pi / 2^24 = pi / 2^23: one angle step; a power-of-two scaling of float(pi), exact.
constexpr float kAngleStep = static_cast<float>(std::numbers::pi / 8388608.0);

inline void philox_round(Philox4x32Counter& c, const Philox4x32Key& k) {
  const std::uint64_t p0 = static_cast<std::uint64_t>(kPhiloxM0) * c[0];
  const std::uint64_t p1 = static_cast<std::uint64_t>(kPhiloxM1) * c[2];
  const auto hi0 = static_cast<std::uint32_t>(p0 >> 32), lo0 = static_cast<std::uint32_t>(p0);
  const auto hi1 = static_cast<std::uint32_t>(p1 >> 32), lo1 = static_cast<std::uint32_t>(p1);
  c = {hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0};
}

// -2 ln(((w >> 8) + 1) * 2^-24), clamped at 0 (it is >= 0 anyway).
inline float neg2_log_uniform(std::uint32_t w) {
  const float m = static_cast<float>((w >> 8) + 1u);  // [1, 2^24], exact
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(m);
  // m = f * 2^ej with f in [0.5, 1); u = m * 2^-24.
  std::int32_t e = static_cast<std::int32_t>(bits >> 23) - 126 - 24;
  const float f = std::bit_cast<float>((bits & 0x007FFFFFu) | 0x3F000000u);
  float x;
  if (f < kSqrtHalf) {
    e -= 1;
    x = (f + f) - 1.0f;
  } else {
    x = f - 1.0f;
  }
  const float z = x * x;
  float y = kLogP0;
  y = y * x + kLogP1;
  y = y * x + kLogP2;
  y = y * x + kLogP3;
  y = y * x + kLogP4;
  y = y * x + kLogP5;
  y = y * x + kLogP6;
  y = y * x + kLogP7;
  y = y * x + kLogP8;
  y = (y * x) * z;
  const float fe = static_cast<float>(e);
  y = y + kLn2Lo * fe;
  y = y + (-0.5f) * z;
  float ln = x + y;
  ln = ln + kLn2Hi * fe;
  const float t = -2.0f * ln;
  return t > 0.0f ? t : 0.0f;
}

// cos and sin of 2 pi (w >> 8) / 2^24.
inline void sincos_turn(std::uint32_t w, float& c_out, float& s_out) {
  const std::int32_t k = static_cast<std::int32_t>(w >> 8);  // [0, 2^24)
  const std::int32_t q_full = (k + (1 << 21)) >> 22;         // nearest quarter turn, [0, 4]
  const std::int32_t d = k - (q_full << 22);                 // [-2^21, 2^21)
  const std::int32_t q = q_full & 3;
  const float a = static_cast<float>(d) * kAngleStep;  // [-pi/4, pi/4)
  const float z = a * a;
  float s = kSinP0;
  s = s * z + kSinP1;
  s = s * z + kSinP2;
  s = ((s * z) * a) + a;
  float c = kCosP0;
  c = c * z + kCosP1;
  c = c * z + kCosP2;
  c = ((c * z) * z) - 0.5f * z;
  c = c + 1.0f;
  // angle = q pi/2 + a: rotate (cos a, sin a) by q quarter turns.
  float cr = (q & 1) ? s : c;
  float sr = (q & 1) ? c : s;
  if (q == 1 || q == 2) cr = -cr;
  if (q & 2) sr = -sr;
  c_out = cr;
  s_out = sr;
}

inline void box_muller(std::uint32_t w_even, std::uint32_t w_odd, float& z0, float& z1) {
  const float r = std::sqrt(neg2_log_uniform(w_even));
  float c, s;
  sincos_turn(w_odd, c, s);
  z0 = r * c;
  z1 = r * s;
}

// The four normals of one block.
inline std::array<float, 4> normals_of_block(const Philox4x32Counter& w) {
  std::array<float, 4> z;
  box_muller(w[0], w[1], z[0], z[1]);
  box_muller(w[2], w[3], z[2], z[3]);
  return z;
}

// ---- SIMD Box-Muller: the same operations, lane by lane. ----
using IntBatch = xsimd::batch<std::int32_t>;
static_assert(IntBatch::size == kFloatLanes, "int32 and float batches must have equal lanes");

inline FloatBatch neg2_log_uniform_simd(IntBatch w) {
  // (w >> 8) as an unsigned shift: mask after the arithmetic shift.
  const IntBatch j = ((w >> 8) & IntBatch(0x00FFFFFF)) + IntBatch(1);
  const FloatBatch m = xsimd::batch_cast<float>(j);  // exact
  const IntBatch bits = xsimd::bitwise_cast<IntBatch>(m);
  const IntBatch e = ((bits >> 23) & IntBatch(0xFF)) - IntBatch(126 + 24);
  const FloatBatch f =
      xsimd::bitwise_cast<FloatBatch>((bits & IntBatch(0x007FFFFF)) | IntBatch(0x3F000000));
  const auto lo = f < FloatBatch(kSqrtHalf);
  // float(e - 1) == float(e) - 1 exactly (|e| <= 26), so this equals the scalar e -= 1.
  const FloatBatch fe =
      xsimd::batch_cast<float>(e) - xsimd::select(lo, FloatBatch(1.0f), FloatBatch(0.0f));
  const FloatBatch x = xsimd::select(lo, (f + f) - FloatBatch(1.0f), f - FloatBatch(1.0f));
  const FloatBatch z = x * x;
  FloatBatch y(kLogP0);
  y = y * x + FloatBatch(kLogP1);
  y = y * x + FloatBatch(kLogP2);
  y = y * x + FloatBatch(kLogP3);
  y = y * x + FloatBatch(kLogP4);
  y = y * x + FloatBatch(kLogP5);
  y = y * x + FloatBatch(kLogP6);
  y = y * x + FloatBatch(kLogP7);
  y = y * x + FloatBatch(kLogP8);
  y = (y * x) * z;
  y = y + FloatBatch(kLn2Lo) * fe;
  y = y + FloatBatch(-0.5f) * z;
  FloatBatch ln = x + y;
  ln = ln + FloatBatch(kLn2Hi) * fe;
  const FloatBatch t = FloatBatch(-2.0f) * ln;
  return xsimd::select(t > FloatBatch(0.0f), t, FloatBatch(0.0f));
}

inline void sincos_turn_simd(IntBatch w, FloatBatch& c_out, FloatBatch& s_out) {
  const IntBatch k = (w >> 8) & IntBatch(0x00FFFFFF);
  const IntBatch q_full = (k + IntBatch(1 << 21)) >> 22;
  const IntBatch d = k - (q_full << 22);
  const IntBatch q = q_full & IntBatch(3);
  const FloatBatch a = xsimd::batch_cast<float>(d) * FloatBatch(kAngleStep);
  const FloatBatch z = a * a;
  FloatBatch s(kSinP0);
  s = s * z + FloatBatch(kSinP1);
  s = s * z + FloatBatch(kSinP2);
  s = ((s * z) * a) + a;
  FloatBatch c(kCosP0);
  c = c * z + FloatBatch(kCosP1);
  c = c * z + FloatBatch(kCosP2);
  c = ((c * z) * z) - FloatBatch(0.5f) * z;
  c = c + FloatBatch(1.0f);
  const FloatBatch qf = xsimd::batch_cast<float>(q);  // 0..3, exact
  const auto odd = (qf == FloatBatch(1.0f)) | (qf == FloatBatch(3.0f));
  const auto neg_c = (qf == FloatBatch(1.0f)) | (qf == FloatBatch(2.0f));
  const auto neg_s = qf >= FloatBatch(2.0f);
  FloatBatch cr = xsimd::select(odd, s, c);
  FloatBatch sr = xsimd::select(odd, c, s);
  cr = xsimd::select(neg_c, -cr, cr);
  sr = xsimd::select(neg_s, -sr, sr);
  c_out = cr;
  s_out = sr;
}

// kFloatLanes consecutive blocks starting at `block`: 4 * kFloatLanes normals into out.
void normals_of_blocks_simd(const Philox4x32Key& key, std::uint64_t stream, std::uint64_t block,
                            float* out) {
  alignas(64) std::int32_t w[4][kFloatLanes];
  for (std::size_t l = 0; l < kFloatLanes; ++l) {
    // Blocks wrap like element indexes (mod 2^62 blocks = 2^64 elements).
    const std::uint64_t bl = (block + l) & ((std::uint64_t{1} << 62) - 1);
    const Philox4x32Counter b = philox4x32_10(philox_counter(stream, bl), key);
    for (std::size_t j = 0; j < 4; ++j) w[j][l] = static_cast<std::int32_t>(b[j]);
  }
  alignas(64) float z[4][kFloatLanes];
  alignas(64) float rad[kFloatLanes];
  for (std::size_t pair = 0; pair < 2; ++pair) {
    const IntBatch we = IntBatch::load_aligned(w[2 * pair]);
    const IntBatch wo = IntBatch::load_aligned(w[2 * pair + 1]);
    // The square root is taken in scalar: IEEE sqrt on every FPU, whereas xsimd 8's NEON
    // float sqrt is a Newton-Raphson approximation (not bit-exact with the reference).
    neg2_log_uniform_simd(we).store_aligned(rad);
    for (float& v : rad) v = std::sqrt(v);
    const FloatBatch r = FloatBatch::load_aligned(rad);
    FloatBatch c, s;
    sincos_turn_simd(wo, c, s);
    (r * c).store_aligned(z[2 * pair]);
    (r * s).store_aligned(z[2 * pair + 1]);
  }
  for (std::size_t l = 0; l < kFloatLanes; ++l) {
    for (std::size_t j = 0; j < 4; ++j) out[4 * l + j] = z[j][l];
  }
}

}  // namespace

Philox4x32Counter philox4x32_10(Philox4x32Counter counter, Philox4x32Key key) {
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      key[0] += kPhiloxW0;
      key[1] += kPhiloxW1;
    }
    philox_round(counter, key);
  }
  return counter;
}

Philox4x32Counter philox_counter(std::uint64_t stream, std::uint64_t block) {
  return {static_cast<std::uint32_t>(block), static_cast<std::uint32_t>(block >> 32),
          static_cast<std::uint32_t>(stream), static_cast<std::uint32_t>(stream >> 32)};
}

Philox4x32Key philox_key(std::uint64_t seed) {
  return {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)};
}

void philox_uint32(std::uint64_t seed, std::uint64_t stream, std::uint64_t offset,
                   std::span<std::uint32_t> out) {
  const Philox4x32Key key = philox_key(seed);
  std::size_t i = 0;
  while (i < out.size()) {
    const std::uint64_t e = offset + i;  // wraps mod 2^64 by design
    const Philox4x32Counter b = philox4x32_10(philox_counter(stream, e / 4), key);
    for (std::uint64_t j = e % 4; j < 4 && i < out.size(); ++j, ++i) out[i] = b[j];
  }
}

void philox_normal_ref(std::uint64_t seed, std::uint64_t stream, std::uint64_t offset,
                       std::span<float> out) {
  const Philox4x32Key key = philox_key(seed);
  std::size_t i = 0;
  while (i < out.size()) {
    const std::uint64_t e = offset + i;
    const auto z = normals_of_block(philox4x32_10(philox_counter(stream, e / 4), key));
    for (std::uint64_t j = e % 4; j < 4 && i < out.size(); ++j, ++i) out[i] = z[j];
  }
}

void philox_normal(std::uint64_t seed, std::uint64_t stream, std::uint64_t offset,
                   std::span<float> out) {
  const Philox4x32Key key = philox_key(seed);
  const std::size_t n = out.size();
  std::size_t i = 0;
  // Head: up to the next block boundary, one block at a time (scalar, same math).
  while (i < n && (offset + i) % 4 != 0) {
    const std::uint64_t e = offset + i;
    const auto z = normals_of_block(philox4x32_10(philox_counter(stream, e / 4), key));
    for (std::uint64_t j = e % 4; j < 4 && i < n; ++j, ++i) out[i] = z[j];
  }
  constexpr std::size_t kGroup = 4 * kFloatLanes;
  for (; n - i >= kGroup; i += kGroup) {
    normals_of_blocks_simd(key, stream, (offset + i) / 4, out.data() + i);
  }
  // Tail.
  while (i < n) {
    const std::uint64_t e = offset + i;
    const auto z = normals_of_block(philox4x32_10(philox_counter(stream, e / 4), key));
    for (std::uint64_t j = e % 4; j < 4 && i < n; ++j, ++i) out[i] = z[j];
  }
}

}  // namespace gendp::kernels
