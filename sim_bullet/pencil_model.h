#pragma once
// Procedural pencil: round or hexagonal body along object x, a sharpened conical tip (wood
// cone ending in a graphite point) at +x, a metal ferrule and eraser at -x. Parts: tip (cone
// and graphite), body, eraser (ferrule and eraser). See object_instance.h for the frame.
#include "sim_bullet/object_instance.h"

namespace gendp::sim {

struct PencilParams {
  double length = 0.17;    // overall, tip point to eraser face (m)
  double radius = 0.0045;  // body radius (hexagonal: circumradius)
  bool hexagonal = true;
  double tip_length = 0.018;         // wood cone + graphite
  double eraser_length = 0.012;      // ferrule + eraser
  double eraser_radius_ratio = 0.9;  // eraser radius / body radius
  std::array<std::uint8_t, 3> body_colour = {230, 180, 30};
  std::array<std::uint8_t, 3> eraser_colour = {230, 120, 140};
  std::array<std::uint8_t, 3> wood_colour = {225, 190, 140};
  Pattern body_pattern = Pattern::kSolid;
  double mass_kg = 0.008;
  void validate() const;  // throws InitError naming the field
};

ObjectInstance make_pencil(const PencilParams& params);

}  // namespace gendp::sim
