#include "sim_bullet/sharpener_model.h"

#include <cmath>
#include <string>

#include "core/init_error.h"

namespace gendp::sim {
namespace {

void require(bool ok, const char* field, const char* rule) {
  if (!ok) throw InitError(std::string("sharpener params: ") + field + " " + rule);
}

struct Slab {
  Vec3 lo, hi;
};

}  // namespace

void SharpenerParams::validate() const {
  for (double h : half_extents)
    require(std::isfinite(h) && h >= 0.01 && h <= 0.2, "half_extents", "must be in [0.01, 0.2] m");
  require(std::isfinite(hole_radius) && hole_radius >= 0.003, "hole_radius", "must be >= 3 mm");
  require(hole_radius <= half_extents[1] - 0.005, "hole_radius",
          "must leave 5 mm walls on the sides");
  require(std::isfinite(hole_height) && hole_height - hole_radius >= 0.005 &&
              hole_height + hole_radius <= 2 * half_extents[2] - 0.005,
          "hole_height", "must leave 5 mm below and above the channel");
  require(
      std::isfinite(hole_depth) && hole_depth >= 0.01 && hole_depth <= 2 * half_extents[0] - 0.005,
      "hole_depth", "must be >= 1 cm and leave a 5 mm back wall");
  require(std::isfinite(mass_kg) && mass_kg > 0, "mass_kg", "must be > 0");
}

ObjectInstance make_sharpener(const SharpenerParams& p) {
  p.validate();
  const double hx = p.half_extents[0], hy = p.half_extents[1], H = 2 * p.half_extents[2];
  const double zc = p.hole_height, hr = p.hole_radius, x_back = hx - p.hole_depth;
  const Slab body[] = {
      {{-hx, -hy, 0}, {hx, hy, zc - hr}},            // below the channel
      {{-hx, -hy, zc + hr}, {hx, hy, H}},            // above
      {{-hx, hr, zc - hr}, {hx, hy, zc + hr}},       // +y side wall
      {{-hx, -hy, zc - hr}, {hx, -hr, zc + hr}},     // -y side wall
      {{-hx, -hr, zc - hr}, {x_back, hr, zc + hr}},  // back wall
  };
  // Dark lining 1 mm thick whose channel-facing faces stand 0.2 mm inside the channel.
  const double t = 0.001, in = 0.0002, e = hr - in;
  const Slab lining[] = {
      {{x_back, -e, zc - e - t}, {hx, e, zc - e}},
      {{x_back, -e, zc + e}, {hx, e, zc + e + t}},
      {{x_back, e, zc - e}, {hx, e + t, zc + e}},
      {{x_back, -e - t, zc - e}, {hx, -e, zc + e}},
      {{x_back + in - t, -e, zc - e}, {x_back + in, e, zc + e}},
  };
  Material body_mat, hole_mat;
  body_mat.base = p.body_colour;
  hole_mat.base = p.hole_colour;
  ObjectInstance inst;
  inst.category = Category::kSharpener;
  TriangleMesh mesh;
  mesh.materials = {body_mat, hole_mat};
  auto add = [&](const Slab& s, std::uint16_t part, const Material& m) {
    const Vec3 c = {(s.lo[0] + s.hi[0]) / 2, (s.lo[1] + s.hi[1]) / 2, (s.lo[2] + s.hi[2]) / 2};
    const Vec3 h = {(s.hi[0] - s.lo[0]) / 2, (s.hi[1] - s.lo[1]) / 2, (s.hi[2] - s.lo[2]) / 2};
    TriangleMesh box = make_box(h, part, m);
    mesh.append(box, RigidTransform::translation(c));
    return box_piece(c, h);
  };
  for (const Slab& s : body) inst.physics.pieces.push_back(add(s, kPartSharpenerBody, body_mat));
  for (const Slab& s : lining) add(s, kPartSharpenerHole, hole_mat);
  // append() added one material per box; fold them back into the two.
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i)
    mesh.material[i] = mesh.part[i] == kPartSharpenerHole ? 1 : 0;
  mesh.materials = {body_mat, hole_mat};
  inst.physics.mass_kg = p.mass_kg;
  inst.physics.centre_of_mass = mesh_volume(mesh).centroid;
  inst.physics.friction = 0.8;
  inst.physics.rest_height = 0.0;
  inst.mesh = std::move(mesh);

  SharpenerKeyFrames kf;
  kf.hole_position = {hx, 0, zc};
  kf.hole_axis = {1, 0, 0};
  kf.hole_radius = hr;
  kf.hole_depth = p.hole_depth;
  inst.sharpener = kf;
  return inst;
}

}  // namespace gendp::sim
