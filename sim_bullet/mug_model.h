#pragma once
// Procedural mug: a lathed body (optional taper, wall thickness, thick bottom) with a swept
// tube handle in the xz-plane on the +x side. Parts: body, handle, rim (top band and lip),
// bottom (base disc and the lowest band of the outer wall). See object_instance.h for the
// object frame and the physics description.
#include "sim_bullet/object_instance.h"

namespace gendp::sim {

enum class HandleShape : std::uint8_t {
  kRound = 0,  // half circle
  kSquare,     // D shape: straight outer side, rounded corners
  kEar,        // wider at the top than at the bottom
};

struct MugParams {
  double body_radius = 0.04;  // outer radius at the bottom (m)
  double height = 0.095;
  double taper = 0.1;   // top radius = body_radius * (1 + taper); >= -0.4
  double wall = 0.005;  // wall thickness
  double bottom_thickness = 0.008;
  HandleShape handle_shape = HandleShape::kRound;
  double handle_span = 0.06;     // vertical distance between the two attachment points
  double handle_reach = 0.035;   // how far the handle's centre line sticks out of the body
  double handle_radius = 0.006;  // tube radius
  double handle_height = 0.5;    // handle centre height as a fraction of the mug height
  Material body_material;        // body colour and pattern (rim and bottom use tints of it)
  std::array<std::uint8_t, 3> handle_colour = {220, 220, 220};
  double mass_kg = 0.25;
  int segments = 40;  // around the body
  // Throws InitError naming the field (handle must fit on the body, etc.).
  void validate() const;
};

// Builds the mesh, physics pieces and key frames; id/category/split/catalog_index are left
// for the caller (the catalog) to fill.
ObjectInstance make_mug(const MugParams& params);

}  // namespace gendp::sim
