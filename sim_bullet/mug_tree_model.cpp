#include "sim_bullet/mug_tree_model.h"

#include <cmath>
#include <string>

#include "core/init_error.h"

namespace gendp::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const char* field, const char* rule) {
  if (!ok) throw InitError(std::string("mug tree params: ") + field + " " + rule);
}

ConvexPiece disc_piece(double radius, double z0, double z1) {
  ConvexPiece p;
  for (int k = 0; k < 16; ++k) {
    const double a = 2 * kPi * k / 16;
    for (double z : {z0, z1}) p.points.push_back({radius * std::cos(a), radius * std::sin(a), z});
  }
  return p;
}

}  // namespace

void MugTreeParams::validate() const {
  require(std::isfinite(base_radius) && base_radius >= 0.03, "base_radius", "must be >= 3 cm");
  require(std::isfinite(base_height) && base_height >= 0.003, "base_height", "must be >= 3 mm");
  require(std::isfinite(trunk_radius) && trunk_radius >= 0.004 && trunk_radius < base_radius,
          "trunk_radius", "must be in [4 mm, base_radius)");
  require(std::isfinite(trunk_height) && trunk_height > base_height + 0.05, "trunk_height",
          "must be > base_height + 5 cm");
  require(std::isfinite(branch_height) && branch_height > base_height &&
              branch_height < trunk_height - trunk_radius,
          "branch_height", "must be on the trunk");
  require(std::isfinite(branch_length) && branch_length >= 0.03, "branch_length",
          "must be >= 3 cm");
  require(
      std::isfinite(branch_elevation_deg) && branch_elevation_deg >= 0 && branch_elevation_deg < 80,
      "branch_elevation_deg", "must be in [0, 80)");
  require(std::isfinite(branch_radius) && branch_radius >= 0.002 && branch_radius < trunk_radius,
          "branch_radius", "must be in [2 mm, trunk_radius)");
  require(std::isfinite(mass_kg) && mass_kg > 0, "mass_kg", "must be > 0");
}

ObjectInstance make_mug_tree(const MugTreeParams& p) {
  p.validate();
  Material wood, branch;
  wood.base = p.colour;
  branch.base = p.branch_colour;
  LatheProfile base;
  base.points = {{p.base_radius, 0.0}, {p.base_radius, p.base_height}};
  base.labels = {kPartTreeBase};
  base.bottom_part = base.top_part = kPartTreeBase;
  LatheProfile trunk;
  trunk.points = {{p.trunk_radius, p.base_height * 0.5},
                  {p.trunk_radius, p.trunk_height - p.trunk_radius * 0.5},
                  {p.trunk_radius * 0.6, p.trunk_height}};
  trunk.labels = {kPartTreeTrunk, kPartTreeTrunk};
  trunk.bottom_part = trunk.top_part = kPartTreeTrunk;

  const double el = p.branch_elevation_deg * kPi / 180.0;
  const Vec3 dir = {std::cos(el), 0.0, std::sin(el)};
  const Vec3 start = {0.0, 0.0, p.branch_height};
  auto along = [&](double s) -> Vec3 {
    return {start[0] + s * dir[0], start[1] + s * dir[1], start[2] + s * dir[2]};
  };
  const double reach = p.trunk_radius + p.branch_length;
  std::vector<Vec3> path;
  for (int i = 0; i <= 4; ++i) path.push_back(along(reach * i / 4.0));

  TriangleMesh mesh = make_lathe(base, 48, wood);
  mesh.append(make_lathe(trunk, 24, wood));
  mesh.append(make_swept_tube(path, p.branch_radius, 12, kPartTreeBranch, branch));
  mesh.append(make_sphere(p.branch_radius * 1.15, 6, 12, kPartTreeBranch, branch),
              RigidTransform::translation(along(reach)));

  ObjectInstance inst;
  inst.category = Category::kMugTree;
  PhysicsDescription& ph = inst.physics;
  ph.pieces.push_back(disc_piece(p.base_radius, 0.0, p.base_height));
  ph.pieces.push_back(disc_piece(p.trunk_radius, p.base_height * 0.5, p.trunk_height));
  // The branch: a 12-sided prism around its centre line (vertices on the rendered tube), from
  // the trunk's axis to the tip, closed by the tip's knob (a ring one radius further out).
  ConvexPiece arm;
  const double br = p.branch_radius;
  const Vec3 side = {0.0, 1.0, 0.0};           // across the branch, horizontal
  const Vec3 normal = {-dir[2], 0.0, dir[0]};  // across the branch, upwards
  for (double s : {0.0, reach}) {
    const Vec3 q = along(s);
    for (int k = 0; k < 12; ++k) {
      const double a = 2 * kPi * k / 12, c = br * std::cos(a), sn = br * std::sin(a);
      arm.points.push_back({q[0] + c * side[0] + sn * normal[0],
                            q[1] + c * side[1] + sn * normal[1],
                            q[2] + c * side[2] + sn * normal[2]});
    }
  }
  arm.points.push_back(along(reach + br));
  ph.pieces.push_back(std::move(arm));
  ph.mass_kg = p.mass_kg;
  ph.centre_of_mass = mesh_volume(mesh).centroid;
  ph.friction = 0.8;
  ph.rest_height = 0.0;
  inst.mesh = std::move(mesh);

  TreeKeyFrames kf;
  kf.branch_root = along(p.trunk_radius);
  kf.branch_tip = along(reach);
  kf.branch_direction = dir;
  kf.branch_radius = br;
  kf.trunk_radius = p.trunk_radius;
  kf.trunk_height = p.trunk_height;
  inst.tree = kf;
  return inst;
}

}  // namespace gendp::sim
