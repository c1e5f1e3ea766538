#include "sim_bullet/pencil_model.h"

#include <cmath>
#include <string>

#include "core/init_error.h"

namespace gendp::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const char* field, const char* rule) {
  if (!ok) throw InitError(std::string("pencil params: ") + field + " " + rule);
}

}  // namespace

void PencilParams::validate() const {
  require(std::isfinite(length) && length >= 0.05 && length <= 0.3, "length",
          "must be in [0.05, 0.3] m");
  require(std::isfinite(radius) && radius >= 0.002 && radius <= 0.01, "radius",
          "must be in [2, 10] mm");
  require(std::isfinite(tip_length) && tip_length >= 0.004 && tip_length <= 0.2 * length,
          "tip_length", "must be in [4 mm, length / 5]");
  require(std::isfinite(eraser_length) && eraser_length >= 0.003 && eraser_length <= 0.2 * length,
          "eraser_length", "must be in [3 mm, length / 5]");
  require(std::isfinite(eraser_radius_ratio) && eraser_radius_ratio >= 0.6 &&
              eraser_radius_ratio <= 1.0,
          "eraser_radius_ratio", "must be in [0.6, 1]");
  require(std::isfinite(mass_kg) && mass_kg > 0, "mass_kg", "must be > 0");
}

ObjectInstance make_pencil(const PencilParams& p) {
  p.validate();
  const double L = p.length, r = p.radius, z0 = -L / 2;
  const double re = r * p.eraser_radius_ratio, rf = r * 0.97, rg = r * 0.3;
  const double le = p.eraser_length, lt = p.tip_length;
  // Materials: 0 body, 1 eraser, 2 ferrule, 3 wood, 4 graphite.
  Material body;
  body.base = p.body_colour;
  body.secondary = {40, 40, 40};
  body.pattern = p.body_pattern;
  body.scale = 0.012f;
  Material eraser, ferrule, wood, graphite;
  eraser.base = p.eraser_colour;
  ferrule.base = {190, 190, 200};
  wood.base = p.wood_colour;
  graphite.base = {50, 50, 55};

  LatheProfile prof;
  prof.points = {{re, z0},     {re, z0 + 0.6 * le}, {rf, z0 + 0.6 * le},     {rf, z0 + le},
                 {r, z0 + le}, {r, L / 2 - lt},     {rg, L / 2 - 0.25 * lt}, {0.0, L / 2}};
  prof.labels = {kPartPencilEraser, kPartPencilEraser, kPartPencilEraser, kPartPencilEraser,
                 kPartPencilBody,   kPartPencilTip,    kPartPencilTip};
  prof.segment_materials = {1, 1, 2, 2, 0, 3, 4};
  prof.bottom_part = kPartPencilEraser;
  prof.bottom_material = 1;
  const int segments = p.hexagonal ? 6 : 20;
  const double phase = p.hexagonal ? kPi / 6 : 0.0;  // a flat face centred on lathe +x
  TriangleMesh lathe = make_lathe(prof, segments, body, phase);
  lathe.materials = {body, eraser, ferrule, wood, graphite};

  // Lathe z -> object x; lathe +x (a flat face for the hexagon) -> object -z (down).
  RigidTransform to_object;
  to_object.r = {0, 0, 1, 0, 1, 0, -1, 0, 0};
  TriangleMesh mesh;
  mesh.append(lathe, to_object);

  ObjectInstance inst;
  inst.category = Category::kPencil;
  PhysicsDescription& ph = inst.physics;
  // Two pieces: the eraser end and the body with the tip (each convex).
  ConvexPiece eraser_piece, body_piece;
  for (const auto& v : mesh.positions) {
    const Vec3 q = {v[0], v[1], v[2]};
    if (v[0] <= z0 + le + 1e-6) eraser_piece.points.push_back(q);
    if (v[0] >= z0 + le - 1e-6) body_piece.points.push_back(q);
  }
  ph.pieces.push_back(std::move(eraser_piece));
  ph.pieces.push_back(std::move(body_piece));
  ph.mass_kg = p.mass_kg;
  ph.centre_of_mass = mesh_volume(mesh).centroid;
  ph.friction = 0.9;
  ph.rest_height = p.hexagonal ? r * std::cos(kPi / 6) : r;
  inst.mesh = std::move(mesh);

  PencilKeyFrames kf;
  kf.tip_point = {L / 2, 0, 0};
  kf.tip_axis = {1, 0, 0};
  kf.eraser_point = {-L / 2, 0, 0};
  const double body_lo = z0 + le, body_hi = L / 2 - lt;
  kf.grasp_centre = {(body_lo + body_hi) / 2, 0, 0};
  kf.grasp_half_length = 0.4 * (body_hi - body_lo);
  kf.radius = r;
  kf.length = L;
  inst.pencil = kf;
  return inst;
}

}  // namespace gendp::sim
