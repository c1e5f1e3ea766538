#pragma once
// Procedural sharpener: a block standing on the table with a horizontal square channel (the
// "hole") opening on its +x face. Built from boxes so the physics pieces leave the channel
// open. Parts: hole (the channel's lining and back wall, dark), body (everything else).
#include "sim_bullet/object_instance.h"

namespace gendp::sim {

struct SharpenerParams {
  Vec3 half_extents = {0.03, 0.035, 0.05};  // block (x depth, y width, z height / 2)
  double hole_height = 0.075;               // channel centre above the table (m)
  double hole_radius = 0.009;               // half the channel's clear width
  double hole_depth = 0.045;                // channel length from the +x face
  std::array<std::uint8_t, 3> body_colour = {60, 110, 200};
  std::array<std::uint8_t, 3> hole_colour = {25, 25, 25};
  double mass_kg = 0.3;
  void validate() const;  // throws InitError naming the field
};

ObjectInstance make_sharpener(const SharpenerParams& params);

}  // namespace gendp::sim
