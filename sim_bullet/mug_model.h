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

// The clear opening of a mug's handle loop in its collision pieces (what the physics collides
// with; the render mesh's loop can be larger). The pieces reaching within `band` of the handle
// plane (object y = 0) are projected on the xz-plane; a vertical strip of half width
// `half_width` (a branch passing along y) is slid outward from the body wall, and at each x
// the gap between the pieces' lowest point above and highest point below `z_ref` (the
// handle centre's height) over the whole strip is measured. The strip position with the
// tallest gap wins: gap height and its centre (x, z). found = false if no strip fits.
struct HandleGap {
  bool found = false;
  double height = 0;  // clear vertical size (m)
  double x = 0, z = 0;
};
HandleGap handle_gap(const PhysicsDescription& physics, double z_ref, double half_width,
                     double band = 0.012);

}  // namespace gendp::sim
