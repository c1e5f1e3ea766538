#pragma once
// Procedural mug tree: a round base, a vertical trunk and one branch leaving the trunk
// towards +x and upwards, on which a mug is hung by its handle. Parts: base, trunk, branch.
#include "sim_bullet/object_instance.h"

namespace gendp::sim {

struct MugTreeParams {
  double base_radius = 0.08, base_height = 0.015;
  double trunk_radius = 0.012, trunk_height = 0.32;
  double branch_height = 0.21;  // where the branch leaves the trunk (centre line, m)
  double branch_length = 0.11;
  double branch_elevation_deg = 25;  // above horizontal
  double branch_radius = 0.0045;     // a real mug tree's branch is 8 - 10 mm thick
  std::array<std::uint8_t, 3> colour = {150, 100, 60};
  std::array<std::uint8_t, 3> branch_colour = {170, 120, 70};
  double mass_kg = 1.5;   // the tasks keep the tree fixed
  void validate() const;  // throws InitError naming the field
};

ObjectInstance make_mug_tree(const MugTreeParams& params);

}  // namespace gendp::sim
