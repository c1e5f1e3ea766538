#pragma once
// Triangle meshes from files, read at init (robot link meshes, imported objects).
//
// Formats, chosen by the file extension (case-insensitive):
//  - Wavefront OBJ (.obj): `v x y z [w]` vertices and `f` faces of 3 or more corners, each
//    corner `i`, `i/t`, `i//n` or `i/t/n`; positive indices are 1-based, negative ones count
//    back from the last vertex read so far. Polygons are fan-triangulated from their first
//    corner (exact for the convex faces exporters write). Every other statement (vt, vn, o,
//    g, s, usemtl, mtllib, l, comments) is ignored.
//  - STL (.stl), binary (80-byte header, uint32 count, 50 bytes per triangle, little endian)
//    when the file size is exactly 84 + 50 * count; otherwise ASCII (`solid` ... `facet
//    normal` / `outer loop` / three `vertex x y z` / `endloop` / `endfacet` ... `endsolid`).
//    Normals in the file are ignored (orientation comes from the vertex order).
//
// Strictness: a non-finite or unparsable number, a face index of 0 or out of range, a face
// with fewer than 3 corners, a truncated or malformed STL, an empty mesh, or a file over
// kMaxMeshFileBytes raises InitError naming the file and the line (OBJ, ASCII STL) or byte
// offset (binary STL) and the problem. Degenerate (zero-area) triangles are kept.
//
// Scale: the URDF `<mesh scale="sx sy sz">` multiplies each coordinate on load; it must be
// finite and non-zero.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace gendp {

inline constexpr std::size_t kMaxMeshFileBytes = std::size_t{512} << 20;

struct TriangleMesh {
  std::vector<std::array<float, 3>> vertices;
  std::vector<std::array<std::int32_t, 3>> triangles;  // counter-clockwise seen from outside

  // Sum of the triangle areas (double accumulation).
  double surface_area() const;
};

// Loads `path` by its extension; throws InitError (see above).
TriangleMesh load_mesh_file(const std::string& path,
                            const std::array<double, 3>& scale = {1.0, 1.0, 1.0});

// Parsers over bytes already read; `name` is the file name used in error messages.
TriangleMesh parse_obj(std::string_view text, const std::string& name);
TriangleMesh parse_stl(std::string_view bytes, const std::string& name);

// Multiplies every vertex by scale; throws InitError (naming `name`) if a factor is zero or
// not finite.
void scale_mesh(TriangleMesh& mesh, const std::array<double, 3>& scale, const std::string& name);

}  // namespace gendp
