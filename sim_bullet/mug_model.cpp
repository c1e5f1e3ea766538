#include "sim_bullet/mug_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/init_error.h"

namespace gendp::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const char* field, const std::string& rule) {
  if (!ok) throw InitError(std::string("mug params: ") + field + " " + rule);
}

std::array<std::uint8_t, 3> tint(const std::array<std::uint8_t, 3>& c, double f) {
  std::array<std::uint8_t, 3> out;
  for (int k = 0; k < 3; ++k)
    out[k] = static_cast<std::uint8_t>(std::clamp(std::lround(c[k] * f), 0L, 255L));
  return out;
}

double outer_radius(const MugParams& p, double z) {
  return p.body_radius * (1.0 + p.taper * z / p.height);
}

// Centre line of the handle in the xz-plane, from the top attachment to the bottom one.
std::vector<Vec3> make_handle_path(const MugParams& p) {
  const double zc = p.handle_height * p.height;
  const double z_top = zc + p.handle_span / 2, z_bot = zc - p.handle_span / 2;
  // Tube ends start inside the wall (but short of the cavity) so the joint is closed.
  const double inset = std::min(0.6 * p.wall, 0.5 * p.handle_radius);
  auto base_x = [&](double z) { return outer_radius(p, z) - inset; };
  const double reach = p.handle_reach + inset;
  std::vector<Vec3> path;
  const int n = 24;
  switch (p.handle_shape) {
    case HandleShape::kRound:
    case HandleShape::kEar:
      for (int i = 0; i <= n; ++i) {
        const double s = static_cast<double>(i) / n;
        const double z = zc + p.handle_span / 2 * std::cos(kPi * s);
        const double widen = p.handle_shape == HandleShape::kEar ? (1.15 - 0.3 * s) : 1.0;
        path.push_back({base_x(z) + reach * std::sin(kPi * s) * widen, 0.0, z});
      }
      break;
    case HandleShape::kSquare: {
      const double corner = std::min(reach, p.handle_span) / 3;
      const double x_out = base_x(zc) + reach;
      // Top arm, corner, straight outer side, corner, bottom arm.
      for (int i = 0; i <= 4; ++i) {
        const double t = i / 4.0;
        path.push_back({base_x(z_top) + t * (x_out - corner - base_x(z_top)), 0.0, z_top});
      }
      for (int i = 1; i <= 4; ++i) {
        const double a = kPi / 2 * i / 4;
        path.push_back(
            {x_out - corner + corner * std::sin(a), 0.0, z_top - corner + corner * std::cos(a)});
      }
      for (int i = 1; i <= 4; ++i) {
        const double t = i / 5.0;
        path.push_back({x_out, 0.0, (z_top - corner) + t * ((z_bot + corner) - (z_top - corner))});
      }
      for (int i = 0; i <= 4; ++i) {
        const double a = kPi / 2 * i / 4;
        path.push_back(
            {x_out - corner + corner * std::cos(a), 0.0, z_bot + corner - corner * std::sin(a)});
      }
      for (int i = 1; i <= 4; ++i) {
        const double t = i / 4.0;
        path.push_back({(x_out - corner) + t * (base_x(z_bot) - (x_out - corner)), 0.0, z_bot});
      }
      break;
    }
  }
  return path;
}

// Convex hull (counter-clockwise) of 2D points (x, z), Andrew's monotone chain.
std::vector<std::array<double, 2>> hull_2d(std::vector<std::array<double, 2>> p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const std::array<double, 2>& o, const std::array<double, 2>& a,
                  const std::array<double, 2>& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  std::vector<std::array<double, 2>> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// The z-range where the vertical line at x crosses the convex polygon; false if it misses.
bool slice_polygon(const std::vector<std::array<double, 2>>& poly, double x, double* lo,
                   double* hi) {
  bool hit = false;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    if (x < std::min(a[0], b[0]) || x > std::max(a[0], b[0])) continue;
    double z0 = 0, z1 = 0;
    if (b[0] == a[0]) {
      z0 = std::min(a[1], b[1]);
      z1 = std::max(a[1], b[1]);
    } else {
      z0 = z1 = a[1] + (x - a[0]) / (b[0] - a[0]) * (b[1] - a[1]);
    }
    *lo = hit ? std::min(*lo, z0) : z0;
    *hi = hit ? std::max(*hi, z1) : z1;
    hit = true;
  }
  return hit;
}

}  // namespace

HandleGap handle_gap(const PhysicsDescription& physics, double z_ref, double half_width,
                     double band) {
  std::vector<std::vector<std::array<double, 2>>> polys;
  double x_max = 0;
  for (const auto& piece : physics.pieces) {
    double ylo = 1e9, yhi = -1e9;
    std::vector<std::array<double, 2>> pts;
    for (const auto& q : piece.points) {
      ylo = std::min(ylo, q[1]);
      yhi = std::max(yhi, q[1]);
      pts.push_back({q[0], q[2]});
      x_max = std::max(x_max, q[0]);
    }
    if (ylo > band || yhi < -band) continue;
    polys.push_back(hull_2d(std::move(pts)));
  }
  HandleGap best;
  constexpr double kStep = 0.0005;
  bool past_wall = false;
  for (double x = 0.0; x <= x_max; x += kStep) {
    double upper = 1e9, lower = -1e9;
    bool blocked = false;
    for (double xs = x - half_width; xs <= x + half_width + 1e-9 && !blocked; xs += kStep) {
      for (const auto& poly : polys) {
        double lo = 0, hi = 0;
        if (!slice_polygon(poly, xs, &lo, &hi)) continue;
        if (lo <= z_ref && hi >= z_ref) {
          blocked = true;  // the body wall or the handle's outer side at the reference height
          break;
        }
        if (lo > z_ref) upper = std::min(upper, lo);
        if (hi < z_ref) lower = std::max(lower, hi);
      }
    }
    if (blocked) past_wall = true;
    if (blocked || !past_wall || upper > 1e8 || lower < -1e8) continue;
    if (!best.found || upper - lower > best.height) {
      best.found = true;
      best.height = upper - lower;
      best.x = x;
      best.z = 0.5 * (upper + lower);
    }
  }
  return best;
}

void MugParams::validate() const {
  require(std::isfinite(body_radius) && body_radius >= 0.02 && body_radius <= 0.08, "body_radius",
          "must be in [0.02, 0.08] m");
  require(std::isfinite(height) && height >= 0.05 && height <= 0.2, "height",
          "must be in [0.05, 0.2] m");
  require(std::isfinite(taper) && taper >= -0.4 && taper <= 0.6, "taper", "must be in [-0.4, 0.6]");
  require(std::isfinite(wall) && wall >= 0.002 &&
              wall <= 0.4 * body_radius * (1 + std::min(0.0, taper)),
          "wall", "must be >= 2 mm and leave a cavity");
  require(std::isfinite(bottom_thickness) && bottom_thickness >= 0.002 &&
              bottom_thickness < 0.5 * height,
          "bottom_thickness", "must be in [2 mm, height / 2)");
  require(std::isfinite(handle_radius) && handle_radius >= 0.002 && handle_radius <= 0.015,
          "handle_radius", "must be in [2, 15] mm");
  require(
      std::isfinite(handle_reach) && handle_reach >= 2.5 * handle_radius && handle_reach <= 0.08,
      "handle_reach", "must be >= 2.5 handle radii (an opening) and <= 0.08 m");
  require(std::isfinite(handle_height) && std::isfinite(handle_span), "handle_height/handle_span",
          "must be finite");
  const double zc = handle_height * height;
  require(handle_span >= 3 * handle_radius && zc - handle_span / 2 >= handle_radius &&
              zc + handle_span / 2 <= height - handle_radius,
          "handle_span", "must open the loop and keep the handle on the body");
  require(body_material.scale > 0, "body_material.scale", "must be > 0");
  require(std::isfinite(mass_kg) && mass_kg > 0, "mass_kg", "must be > 0");
  require(segments >= 8 && segments <= 256, "segments", "must be in [8, 256]");
}

ObjectInstance make_mug(const MugParams& p) {
  p.validate();
  const double H = p.height, r0 = p.body_radius;
  auto r = [&](double z) { return outer_radius(p, z); };
  const double z_band = std::min(0.01, 0.12 * H);  // bottom band of the outer wall
  const double rim_band = std::min(0.008, 0.1 * H);

  // Materials: 0 body, 1 rim, 2 bottom, 3 inside, 4 handle.
  Material rim = p.body_material, bottom = p.body_material, inside = p.body_material;
  rim.pattern = Pattern::kSolid;
  rim.base = tint(p.body_material.base, 1.12);
  bottom.pattern = Pattern::kSolid;
  bottom.base = tint(p.body_material.base, 0.7);
  inside.pattern = Pattern::kSolid;
  inside.base = tint(p.body_material.base, 0.85);
  Material handle;
  handle.base = p.handle_colour;

  LatheProfile prof;
  prof.points = {{r0, 0.0},
                 {r(z_band), z_band},
                 {r(H - rim_band), H - rim_band},
                 {r(H), H},
                 {r(H) - p.wall, H},
                 {r(H - rim_band) - p.wall, H - rim_band},
                 {r(p.bottom_thickness) - p.wall, p.bottom_thickness}};
  prof.labels = {kPartMugBottom, kPartMugBody, kPartMugRim, kPartMugRim, kPartMugRim, kPartMugBody};
  prof.segment_materials = {2, 0, 1, 1, 1, 3};
  prof.bottom_part = kPartMugBottom;
  prof.bottom_material = 2;
  prof.top_part = kPartMugBody;  // the inner floor
  prof.top_material = 3;
  TriangleMesh mesh = make_lathe(prof, p.segments, p.body_material);
  mesh.materials = {p.body_material, rim, bottom, inside};

  const std::vector<Vec3> path = make_handle_path(p);
  TriangleMesh tube = make_swept_tube(path, p.handle_radius, 12, kPartMugHandle, handle);
  mesh.append(tube);

  ObjectInstance inst;
  inst.category = Category::kMug;
  inst.mesh = std::move(mesh);

  // Physics: wall wedges, the bottom slab, handle segments.
  PhysicsDescription& ph = inst.physics;
  const int wedges = 16;
  for (int k = 0; k < wedges; ++k) {
    ConvexPiece piece;
    for (int e = 0; e < 2; ++e) {
      const double a = 2 * kPi * (k + e) / wedges, c = std::cos(a), s = std::sin(a);
      for (double z : {0.0, H}) piece.points.push_back({r(z) * c, r(z) * s, z});
      for (double z : {p.bottom_thickness, H})
        piece.points.push_back({(r(z) - p.wall) * c, (r(z) - p.wall) * s, z});
    }
    ph.pieces.push_back(std::move(piece));
  }
  {
    ConvexPiece slab;
    for (int k = 0; k < 16; ++k) {
      const double a = 2 * kPi * k / 16, c = std::cos(a), s = std::sin(a);
      for (double z : {0.0, p.bottom_thickness}) {
        const double rr = r(z) - 0.5 * p.wall;
        slab.points.push_back({rr * c, rr * s, z});
      }
    }
    ph.pieces.push_back(std::move(slab));
  }
  const double hr = p.handle_radius;
  for (std::size_t i = 0; i + 1 < path.size(); i += 3) {
    const std::size_t j = std::min(path.size() - 1, i + 3);
    ConvexPiece seg;
    for (const Vec3& q : {path[i], path[j]})
      for (int c = 0; c < 8; ++c)
        seg.points.push_back({q[0] + ((c & 1) ? hr : -hr) * 0.8, q[1] + ((c & 2) ? hr : -hr) * 0.8,
                              q[2] + ((c & 4) ? hr : -hr) * 0.8});
    ph.pieces.push_back(std::move(seg));
  }
  ph.mass_kg = p.mass_kg;
  ph.centre_of_mass = mesh_volume(inst.mesh).centroid;
  ph.friction = 0.9;
  ph.rest_height = 0.0;

  // Key frames.
  MugKeyFrames kf;
  const double zc = p.handle_height * H;
  std::size_t outer = 0;
  for (std::size_t i = 0; i < path.size(); ++i)
    if (path[i][0] > path[outer][0]) outer = i;
  const Vec3 grasp = path[outer];
  kf.handle_grasp.r = {0, 0, -1, 0, 1, 0, 1, 0, 0};  // columns: x = +z, y = +y, z = -x
  kf.handle_grasp.t = grasp;
  const double inner_x = grasp[0] - hr;
  kf.handle_centre = {(r(zc) + inner_x) / 2, 0.0, zc};
  kf.handle_axis = {0, 1, 0};
  kf.handle_opening = std::min(inner_x - r(zc), p.handle_span - 2 * hr);
  kf.body_centre = {0, 0, H / 2};
  kf.bottom_centre = {0, 0, 0};
  kf.rim_centre = {0, 0, H};
  kf.body_radius = r(H / 2);
  kf.height = H;
  inst.mug = kf;
  return inst;
}

}  // namespace gendp::sim
