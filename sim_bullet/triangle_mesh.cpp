#include "sim_bullet/triangle_mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/init_error.h"

namespace gendp::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 sub(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec3 normalized(const Vec3& a) {
  const double n = std::sqrt(dot(a, a));
  return n > 0 ? Vec3{a[0] / n, a[1] / n, a[2] / n} : Vec3{0, 0, 0};
}

std::uint32_t push_vertex(TriangleMesh& m, const Vec3& p) {
  m.positions.push_back(
      {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
  return static_cast<std::uint32_t>(m.positions.size() - 1);
}

void push_triangle(TriangleMesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c,
                   std::uint16_t part) {
  if (a == b || b == c || a == c) return;  // degenerate at an apex
  m.triangles.push_back({a, b, c});
  m.part.push_back(part);
  m.material.push_back(0);
}

TriangleMesh empty_with(const Material& material) {
  TriangleMesh m;
  m.materials.push_back(material);
  return m;
}

}  // namespace

RigidTransform RigidTransform::inverse() const {
  RigidTransform inv;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) inv.r[i * 3 + j] = r[j * 3 + i];
  const Vec3 rt = inv.rotate(t);
  inv.t = {-rt[0], -rt[1], -rt[2]};
  return inv;
}

RigidTransform RigidTransform::operator*(const RigidTransform& o) const {
  RigidTransform out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      out.r[i * 3 + j] = r[i * 3 + 0] * o.r[0 * 3 + j] + r[i * 3 + 1] * o.r[1 * 3 + j] +
                         r[i * 3 + 2] * o.r[2 * 3 + j];
  out.t = apply(o.t);
  return out;
}

std::array<double, 16> RigidTransform::matrix4() const {
  return {r[0], r[1], r[2], t[0], r[3], r[4], r[5], t[1], r[6], r[7], r[8], t[2], 0, 0, 0, 1};
}

RigidTransform RigidTransform::translation(const Vec3& t) {
  RigidTransform x;
  x.t = t;
  return x;
}

RigidTransform RigidTransform::from_yaw(double yaw, const Vec3& t) {
  RigidTransform x;
  const double c = std::cos(yaw), s = std::sin(yaw);
  x.r = {c, -s, 0, s, c, 0, 0, 0, 1};
  x.t = t;
  return x;
}

RigidTransform RigidTransform::from_quaternion(const std::array<double, 4>& q_in, const Vec3& t) {
  const double n =
      std::sqrt(q_in[0] * q_in[0] + q_in[1] * q_in[1] + q_in[2] * q_in[2] + q_in[3] * q_in[3]);
  const double x = q_in[0] / n, y = q_in[1] / n, z = q_in[2] / n, w = q_in[3] / n;
  RigidTransform out;
  out.r = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
           2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
           2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
  out.t = t;
  return out;
}

RigidTransform RigidTransform::z_onto(const Vec3& axis, const Vec3& t) {
  const Vec3 z = normalized(axis);
  const Vec3 helper = std::fabs(z[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 x = normalized(cross(helper, z));
  const Vec3 y = cross(z, x);
  RigidTransform out;
  out.r = {x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]};
  out.t = t;
  return out;
}

void TriangleMesh::append(const TriangleMesh& other, const RigidTransform& pose) {
  const auto base = static_cast<std::uint32_t>(positions.size());
  const auto mat_base = static_cast<std::uint8_t>(materials.size());
  for (const auto& p : other.positions) {
    const Vec3 q = pose.apply({p[0], p[1], p[2]});
    positions.push_back(
        {static_cast<float>(q[0]), static_cast<float>(q[1]), static_cast<float>(q[2])});
  }
  for (const auto& t : other.triangles)
    triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  part.insert(part.end(), other.part.begin(), other.part.end());
  for (auto m : other.material) material.push_back(static_cast<std::uint8_t>(m + mat_base));
  materials.insert(materials.end(), other.materials.begin(), other.materials.end());
}

void TriangleMesh::validate(const std::string& what) const {
  if (materials.empty()) throw InitError(what + ": mesh has no materials");
  if (materials.size() > 256) throw InitError(what + ": mesh has more than 256 materials");
  if (part.size() != triangles.size())
    throw InitError(what + ": part labels (" + std::to_string(part.size()) +
                    ") do not match triangles (" + std::to_string(triangles.size()) + ")");
  if (material.size() != triangles.size())
    throw InitError(what + ": material indices (" + std::to_string(material.size()) +
                    ") do not match triangles (" + std::to_string(triangles.size()) + ")");
  for (std::size_t i = 0; i < positions.size(); ++i)
    for (float c : positions[i])
      if (!std::isfinite(c))
        throw InitError(what + ": vertex " + std::to_string(i) + " not finite");
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (auto v : triangles[i])
      if (v >= positions.size())
        throw InitError(what + ": triangle " + std::to_string(i) + " has vertex index " +
                        std::to_string(v) + " >= " + std::to_string(positions.size()));
    if (material[i] >= materials.size())
      throw InitError(what + ": triangle " + std::to_string(i) + " has material " +
                      std::to_string(material[i]) + " of " + std::to_string(materials.size()));
  }
  for (std::size_t i = 0; i < materials.size(); ++i)
    if (!(materials[i].scale > 0) || !std::isfinite(materials[i].scale))
      throw InitError(what + ": material " + std::to_string(i) + " pattern scale must be > 0");
}

std::array<float, 3> TriangleMesh::min_corner() const {
  if (positions.empty()) return {0, 0, 0};
  std::array<float, 3> m = positions[0];
  for (const auto& p : positions)
    for (int i = 0; i < 3; ++i) m[i] = std::min(m[i], p[i]);
  return m;
}

std::array<float, 3> TriangleMesh::max_corner() const {
  if (positions.empty()) return {0, 0, 0};
  std::array<float, 3> m = positions[0];
  for (const auto& p : positions)
    for (int i = 0; i < 3; ++i) m[i] = std::max(m[i], p[i]);
  return m;
}

VolumeCentroid mesh_volume(const TriangleMesh& mesh) {
  VolumeCentroid out;
  double c[3] = {0, 0, 0};
  for (const auto& t : mesh.triangles) {
    const auto& a = mesh.positions[t[0]];
    const auto& b = mesh.positions[t[1]];
    const auto& d = mesh.positions[t[2]];
    const Vec3 pa = {a[0], a[1], a[2]}, pb = {b[0], b[1], b[2]}, pd = {d[0], d[1], d[2]};
    const double v = dot(pa, cross(pb, pd)) / 6.0;  // tetrahedron with the origin
    out.volume += v;
    for (int k = 0; k < 3; ++k) c[k] += v * (pa[k] + pb[k] + pd[k]) / 4.0;
  }
  if (out.volume != 0)
    for (int k = 0; k < 3; ++k) out.centroid[k] = c[k] / out.volume;
  return out;
}

TriangleMesh make_box(const Vec3& h, std::uint16_t part, const Material& material) {
  TriangleMesh m = empty_with(material);
  // Corner index bits: x = bit 0, y = bit 1, z = bit 2.
  for (int i = 0; i < 8; ++i)
    push_vertex(m, {(i & 1) ? h[0] : -h[0], (i & 2) ? h[1] : -h[1], (i & 4) ? h[2] : -h[2]});
  // Each face as 4 corners counter-clockwise seen from outside.
  const std::uint32_t faces[6][4] = {{1, 3, 7, 5}, {0, 4, 6, 2}, {2, 6, 7, 3},
                                     {0, 1, 5, 4}, {4, 5, 7, 6}, {0, 2, 3, 1}};
  for (const auto& f : faces) {
    push_triangle(m, f[0], f[1], f[2], part);
    push_triangle(m, f[0], f[2], f[3], part);
  }
  return m;
}

TriangleMesh make_lathe(const LatheProfile& profile, int segments, const Material& material,
                        double phase) {
  TriangleMesh m = empty_with(material);
  const std::size_t n = profile.points.size();
  if (n < 2 || segments < 3 || profile.labels.size() + 1 != n ||
      (!profile.segment_materials.empty() && profile.segment_materials.size() + 1 != n))
    throw InitError(
        "lathe profile: needs >= 2 points, labels (and materials) = points - 1, segments >= 3");
  auto set_material = [&](std::size_t first, std::uint8_t mat) {
    for (std::size_t k = first; k < m.material.size(); ++k) m.material[k] = mat;
  };
  std::vector<std::uint32_t> ring_start(n);
  std::vector<bool> apex(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = profile.points[i][0], z = profile.points[i][1];
    apex[i] = r <= 0.0;
    if (apex[i]) {
      ring_start[i] = push_vertex(m, {0, 0, z});
    } else {
      ring_start[i] = static_cast<std::uint32_t>(m.positions.size());
      for (int j = 0; j < segments; ++j) {
        const double a = phase + 2 * kPi * j / segments;
        push_vertex(m, {r * std::cos(a), r * std::sin(a), z});
      }
    }
  }
  auto idx = [&](std::size_t i, int j) {
    return apex[i] ? ring_start[i] : ring_start[i] + static_cast<std::uint32_t>(j % segments);
  };
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const std::size_t first = m.triangles.size();
    for (int j = 0; j < segments; ++j) {
      const auto a = idx(i, j), b = idx(i, j + 1), c = idx(i + 1, j + 1), d = idx(i + 1, j);
      push_triangle(m, a, b, c, profile.labels[i]);
      push_triangle(m, a, c, d, profile.labels[i]);
    }
    if (!profile.segment_materials.empty()) set_material(first, profile.segment_materials[i]);
  }
  if (!apex[0]) {
    const std::size_t first = m.triangles.size();
    const auto c = push_vertex(m, {0, 0, profile.points[0][1]});
    for (int j = 0; j < segments; ++j)
      push_triangle(m, c, idx(0, j + 1), idx(0, j), profile.bottom_part);
    set_material(first, profile.bottom_material);
  }
  if (!apex[n - 1]) {
    const std::size_t first = m.triangles.size();
    const auto c = push_vertex(m, {0, 0, profile.points[n - 1][1]});
    for (int j = 0; j < segments; ++j)
      push_triangle(m, c, idx(n - 1, j), idx(n - 1, j + 1), profile.top_part);
    set_material(first, profile.top_material);
  }
  return m;
}

TriangleMesh make_sphere(double radius, int rings, int segments, std::uint16_t part,
                         const Material& material) {
  if (rings < 3) throw InitError("sphere: rings must be >= 3");
  LatheProfile p;
  for (int i = 0; i <= rings; ++i) {
    const double a = kPi * i / rings;
    p.points.push_back({i == 0 || i == rings ? 0.0 : radius * std::sin(a), -radius * std::cos(a)});
  }
  p.labels.assign(rings, part);
  return make_lathe(p, segments, material);
}

TriangleMesh make_swept_tube(const std::vector<Vec3>& path, double tube_radius, int sides,
                             std::uint16_t part, const Material& material) {
  if (path.size() < 2 || sides < 3 || !(tube_radius > 0))
    throw InitError("swept tube: needs >= 2 path points, sides >= 3, radius > 0");
  TriangleMesh m = empty_with(material);
  const std::size_t n = path.size();
  // Parallel-transported frame (T, N, B) with N x B = T.
  std::vector<Vec3> tangent(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 a = path[k == 0 ? 0 : k - 1], b = path[k + 1 < n ? k + 1 : n - 1];
    tangent[k] = normalized(sub(b, a));
  }
  Vec3 normal =
      normalized(cross(tangent[0], std::fabs(tangent[0][2]) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0}));
  std::vector<std::uint32_t> ring(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3& t = tangent[k];
    // Remove the tangential part of the previous normal (transport).
    const double d = dot(normal, t);
    normal = normalized({normal[0] - d * t[0], normal[1] - d * t[1], normal[2] - d * t[2]});
    const Vec3 binormal = cross(t, normal);
    ring[k] = static_cast<std::uint32_t>(m.positions.size());
    for (int j = 0; j < sides; ++j) {
      const double a = 2 * kPi * j / sides, c = std::cos(a), s = std::sin(a);
      push_vertex(m, {path[k][0] + tube_radius * (c * normal[0] + s * binormal[0]),
                      path[k][1] + tube_radius * (c * normal[1] + s * binormal[1]),
                      path[k][2] + tube_radius * (c * normal[2] + s * binormal[2])});
    }
  }
  auto idx = [&](std::size_t k, int j) { return ring[k] + static_cast<std::uint32_t>(j % sides); };
  for (std::size_t k = 0; k + 1 < n; ++k)
    for (int j = 0; j < sides; ++j) {
      const auto a = idx(k, j), b = idx(k, j + 1), c = idx(k + 1, j + 1), d = idx(k + 1, j);
      // (b - a) x (c - a) ~ ring direction x tangent = outward radial.
      push_triangle(m, a, b, c, part);
      push_triangle(m, a, c, d, part);
    }
  const auto c0 = push_vertex(m, path[0]);
  const auto c1 = push_vertex(m, path[n - 1]);
  for (int j = 0; j < sides; ++j) {
    push_triangle(m, c0, idx(0, j + 1), idx(0, j), part);
    push_triangle(m, c1, idx(n - 1, j), idx(n - 1, j + 1), part);
  }
  return m;
}

TriangleMesh from_mesh_file(const gendp::TriangleMesh& in, std::uint16_t part,
                            const Material& material, const std::string& what) {
  TriangleMesh m = empty_with(material);
  m.positions = in.vertices;
  for (const auto& t : in.triangles) {
    for (auto v : t)
      if (v < 0 || static_cast<std::size_t>(v) >= in.vertices.size())
        throw InitError(what + ": triangle index " + std::to_string(v) + " out of range");
    m.triangles.push_back({static_cast<std::uint32_t>(t[0]), static_cast<std::uint32_t>(t[1]),
                           static_cast<std::uint32_t>(t[2])});
  }
  m.part.assign(m.triangles.size(), part);
  m.material.assign(m.triangles.size(), 0);
  m.validate(what);
  return m;
}

}  // namespace gendp::sim
