#include "core/mesh_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <tuple>

#include "core/init_error.h"
#include "tests/support/robot_test_assets.h"

namespace gendp {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The InitError message of fn(), or "" if it did not throw.
template <class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

void put_f32(std::string& out, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((u >> (8 * i)) & 0xff));
}

// Binary STL of the given triangles, written byte by byte (little endian).
std::string binary_stl(const std::vector<std::array<std::array<float, 3>, 3>>& tris) {
  std::string out(80, ' ');
  const auto n = static_cast<std::uint32_t>(tris.size());
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xff));
  for (const auto& t : tris) {
    for (int c = 0; c < 3; ++c) put_f32(out, 0.0f);  // normal (ignored)
    for (const auto& v : t) {
      for (float c : v) put_f32(out, c);
    }
    out.push_back(0);
    out.push_back(0);
  }
  return out;
}

double signed_volume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) {
    const auto& a = m.vertices[t[0]];
    const auto& b = m.vertices[t[1]];
    const auto& c = m.vertices[t[2]];
    v += (double{a[0]} * (double{b[1]} * c[2] - double{b[2]} * c[1]) -
          double{a[1]} * (double{b[0]} * c[2] - double{b[2]} * c[0]) +
          double{a[2]} * (double{b[0]} * c[1] - double{b[1]} * c[0])) /
         6.0;
  }
  return v;
}

// Closed and consistently oriented: every directed edge (by exact vertex coordinates) appears
// once and its reverse once.
bool closed_and_oriented(const TriangleMesh& m) {
  using Key = std::tuple<float, float, float, float, float, float>;
  std::map<Key, int> edges;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) {
      const auto& a = m.vertices[t[k]];
      const auto& b = m.vertices[t[(k + 1) % 3]];
      ++edges[{a[0], a[1], a[2], b[0], b[1], b[2]}];
    }
  }
  for (const auto& [e, count] : edges) {
    const auto [ax, ay, az, bx, by, bz] = e;
    const auto rev = edges.find({bx, by, bz, ax, ay, az});
    if (count != 1 || rev == edges.end() || rev->second != 1) return false;
  }
  return true;
}

std::string temp_file(const std::string& name, const std::string& bytes) {
  const auto dir = std::filesystem::temp_directory_path() / "gendp_mesh_file_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

TEST(MeshFile, ObjFanTriangulatesPolygonsAndResolvesNegativeIndices) {
  const std::string obj =
      "# unit square and a triangle\n"
      "o square\n"
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vt 0 0\nvn 0 0 1\n"
      "f 1/1/1 2/1/1 3//1 4\n"
      "v 0 0 1\r\nv 1 0 1\nv +0.5 1 1.0e0\n"
      "f -3 -2 -1\n";
  const TriangleMesh m = parse_obj(obj, "square.obj");
  ASSERT_EQ(m.vertices.size(), 7u);
  ASSERT_EQ(m.triangles.size(), 3u);
  EXPECT_EQ(m.triangles[0], (std::array<std::int32_t, 3>{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (std::array<std::int32_t, 3>{0, 2, 3}));
  EXPECT_EQ(m.triangles[2], (std::array<std::int32_t, 3>{4, 5, 6}));
  EXPECT_EQ(m.vertices[6][0], 0.5f);
  EXPECT_NEAR(m.surface_area(), 1.0 + 0.5, 1e-12);
}

TEST(MeshFile, AsciiAndBinaryStlGiveTheSameTriangles) {
  const std::string ascii =
      "solid tri\n"
      "  facet normal 0 0 1\n    outer loop\n"
      "      vertex 0 0 0\n      vertex 2 0 0\n      vertex 0 3 0\n"
      "    endloop\n  endfacet\n"
      "  facet normal 0 0 1\n    outer loop\n"
      "      vertex 0 0 1\n      vertex 1 0 1\n      vertex 0 1 1\n"
      "    endloop\n  endfacet\n"
      "endsolid tri\n";
  const TriangleMesh a = parse_stl(ascii, "tri.stl");
  const TriangleMesh b = parse_stl(
      binary_stl({{{{0, 0, 0}, {2, 0, 0}, {0, 3, 0}}}, {{{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}}}),
      "tri.stl");
  ASSERT_EQ(a.triangles.size(), 2u);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_NEAR(a.surface_area(), 3.0 + 0.5, 1e-12);
  // A binary file whose header happens to start with "solid" is still binary.
  std::string tricky = binary_stl({{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}});
  tricky.replace(0, 5, "solid");
  EXPECT_EQ(parse_stl(tricky, "tricky.stl").triangles.size(), 1u);
}

// The repository's Panda meshes: closed, outward, and of the volume of their primitives.
TEST(MeshFile, PandaMeshesAreClosedWithTheirPrimitiveVolumes) {
  const auto prism = [](double r, double h) {  // 24-sided cylinder of make_meshes.py
    return 0.5 * 24 * r * r * std::sin(2 * kPi / 24) * h;
  };
  struct Case {
    const char* file;
    double volume;
  };
  const Case cases[] = {
      {"link0.obj", prism(0.10, 0.03) + prism(0.07, 0.12)},
      {"link1.obj", prism(0.065, 0.125) + prism(0.065, 0.14)},
      {"link5.obj", prism(0.06, 0.185) + prism(0.06, 0.13)},
      // Hand: 0.2 wide extrusion of a 0.06 x 0.058 section with two 12 x 13 mm chamfers.
      {"hand.stl", 0.2 * (0.06 * 0.058 - 2 * 0.5 * 0.012 * 0.013)},
  };
  for (const Case& c : cases) {
    const TriangleMesh m = load_mesh_file(test::panda_mesh_path(c.file));
    EXPECT_TRUE(closed_and_oriented(m)) << c.file;
    EXPECT_NEAR(signed_volume(m), c.volume, 1e-5 * c.volume) << c.file;
  }
  for (const char* f :
       {"link2.obj", "link3.obj", "link4.obj", "link6.obj", "link7.obj", "finger.stl"}) {
    const TriangleMesh m = load_mesh_file(test::panda_mesh_path(f));
    EXPECT_TRUE(closed_and_oriented(m)) << f;
    EXPECT_GT(signed_volume(m), 0.0) << f;
  }
}

TEST(MeshFile, ScaleMultipliesCoordinatesAndKeepsOrientation) {
  const std::string path = test::panda_mesh_path("hand.stl");
  const TriangleMesh one = load_mesh_file(path);
  const TriangleMesh two = load_mesh_file(path, {2.0, 2.0, 2.0});
  EXPECT_NEAR(two.surface_area(), 4 * one.surface_area(), 1e-9);
  EXPECT_NEAR(signed_volume(two), 8 * signed_volume(one), 1e-9);
  const TriangleMesh mirrored = load_mesh_file(path, {-1.0, 1.0, 1.0});
  EXPECT_NEAR(signed_volume(mirrored), signed_volume(one), 1e-12);
  EXPECT_EQ(mirrored.vertices[0][0], -one.vertices[0][0]);
  const std::array<double, 3> bad_scales[] = {{0, 1, 1}, {1, NAN, 1}, {1, 1, INFINITY}};
  for (const auto& bad : bad_scales) {
    const std::string msg = error_of([&] { load_mesh_file(path, bad); });
    EXPECT_NE(msg.find("hand.stl"), std::string::npos) << msg;
    EXPECT_NE(msg.find("scale"), std::string::npos) << msg;
  }
}

TEST(MeshFile, ObjErrorsNameTheFileLineAndProblem) {
  struct Case {
    const char* text;
    const char* want;
  };
  const Case cases[] = {
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", "line 4: face index 0 out of range"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "line 4: face index 4 out of range"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", "line 4: face index -4 out of range"},
      {"v 0 0 0\nv 1 0 0\nf 1 2\n", "line 3: face with 2 corners"},
      {"v 0 0 0\nv 1 nan 0\n", "line 2: non-finite vertex coordinate 'nan'"},
      {"v 0 0 0\nv 1 1e999 0\n", "line 2: non-finite vertex coordinate"},
      {"v 0 0 0\nv inf 0 0\n", "line 2: non-finite"},
      {"v 0 0\n", "line 1: vertex with fewer than 3 coordinates"},
      {"v 0 0 x\n", "line 1: 'x' is not a number"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3x\n", "line 4: bad face index '3x'"},
      {"v 0 0 0\n", "no triangles"},
      {"", "no triangles"},
  };
  for (const Case& c : cases) {
    const std::string msg = error_of([&] { parse_obj(c.text, "bad.obj"); });
    EXPECT_NE(msg.find("'bad.obj'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.want), std::string::npos) << "want '" << c.want << "' in: " << msg;
  }
}

TEST(MeshFile, StlErrorsNameTheFileAndOffset) {
  const std::string good = binary_stl({{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}});
  std::string nan_vertex = good;
  const float nan = std::nanf("");
  std::memcpy(&nan_vertex[84 + 12 + 12 + 4], &nan, 4);  // triangle 0, vertex 1, y
  struct Case {
    std::string bytes;
    const char* want;
  };
  const Case cases[] = {
      {good.substr(0, good.size() - 1), "binary STL size mismatch: header says 1 triangles"},
      {good + "x", "binary STL size mismatch"},
      {nan_vertex, "byte 112 (triangle 0): non-finite vertex coordinate"},
      {"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n",
       "line 5: truncated ASCII STL"},
      {"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n",
       "line 6: facet with 2 vertices"},
      {"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 nan "
       "0\nendloop\nendfacet\nendsolid\n",
       "line 6: non-finite vertex coordinate"},
      {"solid x\nvertex 0 0 0\n", "line 2: unexpected 'vertex'"},
      {"solid x\nfacet normal 0 0 1\nouter loop\nbanana\n", "line 4: unknown ASCII STL keyword"},
      {"solid x\nendsolid x\n", "no triangles"},
      {"garbage", "neither binary STL"},
      {std::string(100, '\xff'), "binary STL size mismatch"},
  };
  for (const Case& c : cases) {
    const std::string msg = error_of([&] { parse_stl(c.bytes, "bad.stl"); });
    EXPECT_NE(msg.find("'bad.stl'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.want), std::string::npos) << "want '" << c.want << "' in: " << msg;
  }
}

TEST(MeshFile, FileErrors) {
  EXPECT_NE(error_of([] { load_mesh_file("/nonexistent/dir/part.stl"); }).find("cannot open"),
            std::string::npos);
  const std::string ply = temp_file("part.ply", "ply\n");
  EXPECT_NE(error_of([&] { load_mesh_file(ply); }).find("unsupported mesh format '.ply'"),
            std::string::npos);
  const std::string trunc = temp_file("trunc.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2");
  const std::string msg = error_of([&] { load_mesh_file(trunc); });
  EXPECT_NE(msg.find(trunc + "' line 4: face with 2 corners"), std::string::npos) << msg;
  const std::string upper = temp_file("UPPER.OBJ", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(load_mesh_file(upper).triangles.size(), 1u);
}

// Random corruption of valid files: every result is either a valid mesh (finite vertices,
// indices in range) or an InitError naming the file; nothing else escapes, nothing crashes.
void fuzz(const std::string& valid, bool obj, std::uint32_t seed) {
  std::mt19937 rng(seed);
  const std::string junk = "0123456789 -+.eE/\nfvnan#solid";
  int accepted = 0, rejected = 0;
  for (int iter = 0; iter < 1500; ++iter) {
    std::string bytes = valid;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !bytes.empty(); ++e) {
      const std::size_t at = rng() % bytes.size();
      switch (rng() % 4) {
        case 0:
          bytes[at] = static_cast<char>(rng() & 0xff);
          break;
        case 1:
          bytes[at] = junk[rng() % junk.size()];
          break;
        case 2:
          bytes.resize(at);
          break;
        default:
          bytes.insert(at, 1, junk[rng() % junk.size()]);
          break;
      }
    }
    try {
      const TriangleMesh m = obj ? parse_obj(bytes, "fuzz.mesh") : parse_stl(bytes, "fuzz.mesh");
      ASSERT_FALSE(m.triangles.empty());
      for (const auto& v : m.vertices) {
        for (float c : v) ASSERT_TRUE(std::isfinite(c));
      }
      for (const auto& t : m.triangles) {
        for (auto i : t) ASSERT_TRUE(i >= 0 && static_cast<std::size_t>(i) < m.vertices.size());
      }
      ++accepted;
    } catch (const InitError& e) {
      ASSERT_NE(std::string(e.what()).find("'fuzz.mesh'"), std::string::npos) << e.what();
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_EQ(accepted + rejected, 1500);  // every mutation was either accepted or rejected
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(MeshFile, FuzzedObjIsRejectedCleanly) {
  fuzz(read_all(test::panda_mesh_path("link3.obj")), true, 1);
}

TEST(MeshFile, FuzzedBinaryStlIsRejectedCleanly) {
  fuzz(read_all(test::panda_mesh_path("hand.stl")), false, 2);
}

TEST(MeshFile, FuzzedAsciiStlIsRejectedCleanly) {
  const std::string ascii =
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
      "endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 1\nvertex 1 0 1\n"
      "vertex 0 1 1\nendloop\nendfacet\nendsolid t\n";
  fuzz(ascii, false, 3);
}

}  // namespace
}  // namespace gendp
