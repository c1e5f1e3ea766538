#pragma once
// The twin's scene mesh: an indexed triangle mesh in its object's local frame (metres), with
// one part label and one material per triangle, plus the rigid transforms that place it.
//
// Materials carry a base colour and a procedural pattern (stripes / checker / dots) evaluated
// by the rasteriser in object-local coordinates, so a pattern sticks to the object as it moves.
// Part labels are the global ids of object_catalog.h (PartId: mug handle, pencil tip, ...);
// 0 is "no part" (background).
//
// Triangles are counter-clockwise seen from outside (outward normal = (b - a) x (c - a)); the
// rasteriser culls back faces, so closed meshes must keep this orientation. The builders
// below produce closed, consistently oriented meshes.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/mesh_file.h"

namespace gendp::sim {

using Vec3 = std::array<double, 3>;

// p_parent = R p_local + t; R row-major. Used for object poses (object -> world) and
// camera extrinsics (world -> camera).
struct RigidTransform {
  std::array<double, 9> r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  Vec3 t = {0, 0, 0};

  Vec3 apply(const Vec3& p) const {
    return {r[0] * p[0] + r[1] * p[1] + r[2] * p[2] + t[0],
            r[3] * p[0] + r[4] * p[1] + r[5] * p[2] + t[1],
            r[6] * p[0] + r[7] * p[1] + r[8] * p[2] + t[2]};
  }
  Vec3 rotate(const Vec3& v) const {
    return {r[0] * v[0] + r[1] * v[1] + r[2] * v[2], r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
            r[6] * v[0] + r[7] * v[1] + r[8] * v[2]};
  }
  RigidTransform inverse() const;
  // (this * o)(p) = this(o(p)).
  RigidTransform operator*(const RigidTransform& o) const;
  // Row-major 4 x 4 (the layout episodes record extrinsics in).
  std::array<double, 16> matrix4() const;

  static RigidTransform translation(const Vec3& t);
  // Rotation about the world z axis by yaw radians, then translation.
  static RigidTransform from_yaw(double yaw, const Vec3& t);
  // Quaternion (x, y, z, w; normalised here) and translation, e.g. a Bullet body pose.
  static RigidTransform from_quaternion(const std::array<double, 4>& xyzw, const Vec3& t);
  // Rotation taking +z onto the unit vector `axis` (any twist), then translation.
  static RigidTransform z_onto(const Vec3& axis, const Vec3& t);
};

enum class Pattern : std::uint8_t {
  kSolid = 0,
  kStripes,  // horizontal bands along local z: period = scale
  kChecker,  // checker on (angle around local z * radius-free arc, z): cell = scale
  kDots,     // dots on a (angle, z) lattice: spacing = scale, dot radius = scale / 4
};

struct Material {
  std::array<std::uint8_t, 3> base = {200, 200, 200};
  std::array<std::uint8_t, 3> secondary = {40, 40, 40};  // the pattern's second colour
  Pattern pattern = Pattern::kSolid;
  float scale = 0.01f;  // pattern period in metres (> 0)
};

struct TriangleMesh {
  std::vector<std::array<float, 3>> positions;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::uint16_t> part;     // per triangle
  std::vector<std::uint8_t> material;  // per triangle, index into materials
  std::vector<Material> materials;     // at least one

  std::size_t vertex_count() const { return positions.size(); }
  std::size_t triangle_count() const { return triangles.size(); }

  // Appends `other` (positions transformed by `pose`), keeping its parts and remapping its
  // materials after this mesh's.
  void append(const TriangleMesh& other, const RigidTransform& pose = {});
  // Throws InitError naming `what` when indices are out of range, a per-triangle array has
  // the wrong length, a material index is out of range, there are no materials, a
  // position is not finite, or a pattern scale is not > 0.
  void validate(const std::string& what) const;
  // Axis-aligned bounds of the positions (zeros for an empty mesh).
  std::array<float, 3> min_corner() const;
  std::array<float, 3> max_corner() const;
};

// Signed volume and centroid of a closed mesh by the divergence theorem (positive for
// outward-facing triangles). Closed pieces that overlap are counted twice.
struct VolumeCentroid {
  double volume = 0;
  Vec3 centroid = {0, 0, 0};
};
VolumeCentroid mesh_volume(const TriangleMesh& mesh);

// Closed primitive builders (one part label, material 0 = `material`).
TriangleMesh make_box(const Vec3& half_extents, std::uint16_t part, const Material& material);
// UV sphere of `rings` latitude bands and `segments` longitude segments (>= 3 each).
TriangleMesh make_sphere(double radius, int rings, int segments, std::uint16_t part,
                         const Material& material);

// A solid of revolution about local z: the profile is a polyline of (radius, z) points from
// bottom to top; radius 0 at an end closes it with a point, otherwise the end gets a flat
// cap. Side triangles between profile points i and i+1 get part labels[i] (labels has
// profile.size() - 1 entries); the bottom cap gets bottom_part, the top cap top_part.
// segments >= 3 around (6 with phase pi/6 gives a hexagonal prism with a face centred on +x).
// The profile may turn back down (e.g. a mug's inner wall): triangles face to the right of
// the profile's direction of travel in the (radius, z) half-plane, so going up the outside
// and down the inside gives outward normals. Optional per-segment material indices (empty =
// all 0); the caller then sets mesh.materials to the full list.
struct LatheProfile {
  std::vector<std::array<double, 2>> points;  // (radius, z)
  std::vector<std::uint16_t> labels;          // per profile segment
  std::uint16_t bottom_part = 0, top_part = 0;
  std::vector<std::uint8_t> segment_materials;  // per profile segment, or empty
  std::uint8_t bottom_material = 0, top_material = 0;
};
TriangleMesh make_lathe(const LatheProfile& profile, int segments, const Material& material,
                        double phase = 0.0);

// A tube: a circle of radius `tube_radius` swept along a polyline path (open ends capped),
// `sides` >= 3 around. Used for mug handles and tree branches.
TriangleMesh make_swept_tube(const std::vector<Vec3>& path, double tube_radius, int sides,
                             std::uint16_t part, const Material& material);

// A mesh loaded by core/mesh_file.h (robot links, OBJ/STL files) as a scene mesh: every
// triangle gets `part` and `material`. Throws InitError naming `what` on bad indices.
TriangleMesh from_mesh_file(const gendp::TriangleMesh& mesh, std::uint16_t part,
                            const Material& material, const std::string& what);

// A scene entry: a mesh placed in the world. The mesh is not owned and must outlive the
// scene. instance_label 0 means "not an object" in the instance image.
struct SceneObject {
  const TriangleMesh* mesh = nullptr;
  RigidTransform pose;  // object -> world
  std::uint16_t instance_label = 0;
  bool visible = true;
};

struct Scene {
  std::vector<SceneObject> objects;
};

}  // namespace gendp::sim
