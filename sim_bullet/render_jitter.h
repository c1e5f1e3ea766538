#pragma once
// Per-seed appearance randomisation of the twin's renders: light direction / colour /
// ambient jitter and object colour jitter. Pure functions of (input, seed) through Philox
// integers (kernels/philox.h), so an episode's seed fixes its look on every platform.
#include <cstdint>

#include "sim_bullet/rasterizer.h"
#include "sim_bullet/triangle_mesh.h"

namespace gendp::sim {

struct LightingJitter {
  double direction_deg = 25.0;  // the light direction is tilted by up to this, any azimuth
  float colour = 0.10f;         // light colour per channel *= 1 + U(-colour, colour)
  float intensity = 0.15f;      // light and ambient both *= 1 + U(-intensity, intensity)
  float ambient = 0.05f;        // ambient per channel += U(-ambient, ambient)
};

// base jittered by seed. A zero LightingJitter returns base unchanged.
Lighting jitter_lighting(const Lighting& base, const LightingJitter& jitter, std::uint64_t seed);

// Multiplies every material colour channel (base and secondary) of `mesh` by
// 1 + U(-amount, amount), one draw per material and channel, clamped to [0, 255].
void jitter_colours(TriangleMesh& mesh, float amount, std::uint64_t seed);

}  // namespace gendp::sim
