#include "sim_bullet/render_jitter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>

#include "kernels/philox.h"

namespace gendp::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kLightingStream = 0x6C69676874ull, kColourStream = 0x636F6C6F72ull;

// Uniform in [-1, 1) from one Philox word: exact 24-bit fraction.
double signed_unit(std::uint32_t w) {
  return static_cast<double>(w >> 8) * (2.0 / 16777216.0) - 1.0;
}

}  // namespace

Lighting jitter_lighting(const Lighting& base, const LightingJitter& j, std::uint64_t seed) {
  std::array<std::uint32_t, 12> w{};
  kernels::philox_uint32(seed, kLightingStream, 0, std::span<std::uint32_t>(w.data(), w.size()));
  Lighting out = base;
  // Tilt the direction by an angle in [0, direction_deg] about a random horizontal-ish axis.
  Vec3 d = base.direction_to_light;
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (n > 0 && j.direction_deg > 0) {
    d = {d[0] / n, d[1] / n, d[2] / n};
    const double tilt = (signed_unit(w[0]) * 0.5 + 0.5) * j.direction_deg * kPi / 180.0;
    const double az = (signed_unit(w[1]) * 0.5 + 0.5) * 2 * kPi;
    const RigidTransform frame = RigidTransform::z_onto(d, {0, 0, 0});
    const Vec3 local = {std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az),
                        std::cos(tilt)};
    out.direction_to_light = frame.rotate(local);
  }
  const double gain = 1.0 + j.intensity * signed_unit(w[2]);
  for (int k = 0; k < 3; ++k) {
    out.light_colour[k] = static_cast<float>(
        std::max(0.0, base.light_colour[k] * gain * (1.0 + j.colour * signed_unit(w[3 + k]))));
    out.ambient[k] = static_cast<float>(
        std::max(0.0, base.ambient[k] * gain + j.ambient * signed_unit(w[6 + k])));
  }
  return out;
}

void jitter_colours(TriangleMesh& mesh, float amount, std::uint64_t seed) {
  if (amount == 0) return;
  for (std::size_t m = 0; m < mesh.materials.size(); ++m) {
    std::array<std::uint32_t, 6> w{};
    kernels::philox_uint32(seed, kColourStream + m, 0,
                           std::span<std::uint32_t>(w.data(), w.size()));
    Material& mat = mesh.materials[m];
    for (int k = 0; k < 3; ++k) {
      auto scale = [&](std::uint8_t c, std::uint32_t word) {
        const double v = c * (1.0 + amount * signed_unit(word));
        return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
      };
      mat.base[k] = scale(mat.base[k], w[k]);
      mat.secondary[k] = scale(mat.secondary[k], w[3 + k]);
    }
  }
}

}  // namespace gendp::sim
