#include "core/mesh_file.h"

#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include "core/init_error.h"

namespace gendp {
namespace {

[[noreturn]] void fail_line(const std::string& name, std::size_t line, const std::string& what) {
  throw InitError("mesh file '" + name + "' line " + std::to_string(line) + ": " + what);
}

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw InitError("mesh file '" + name + "': " + what);
}

// Whitespace-separated tokens of one line.
class Tokens {
 public:
  explicit Tokens(std::string_view line) : rest_(line) {}
  bool next(std::string_view& tok) {
    std::size_t i = 0;
    while (i < rest_.size() && is_space(rest_[i])) ++i;
    if (i == rest_.size()) return false;
    std::size_t j = i;
    while (j < rest_.size() && !is_space(rest_[j])) ++j;
    tok = rest_.substr(i, j - i);
    rest_ = rest_.substr(j);
    return true;
  }

 private:
  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
  }
  std::string_view rest_;
};

// A whole-token number; a magnitude beyond double parses as infinity (rejected later).
bool parse_double(std::string_view tok, double& out) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  if (tok.empty()) return false;
  const auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), out);
  if (ptr != tok.data() + tok.size()) return false;
  if (ec == std::errc::result_out_of_range) {
    out = std::strtod(std::string(tok).c_str(), nullptr);  // +-HUGE_VAL, or 0 on underflow
    return true;
  }
  return ec == std::errc();
}

float checked_coordinate(std::string_view tok, const std::string& name, std::size_t line) {
  double v = 0;
  if (!parse_double(tok, v)) {
    fail_line(name, line, "'" + std::string(tok) + "' is not a number");
  }
  if (!std::isfinite(v) || std::abs(v) > std::numeric_limits<float>::max()) {
    fail_line(name, line, "non-finite vertex coordinate '" + std::string(tok) + "'");
  }
  return static_cast<float>(v);
}

// Splits text into lines (\n, \r\n) and calls fn(line_number, line) for each.
template <class Fn>
void for_each_line(std::string_view text, Fn&& fn) {
  std::size_t line_no = 1;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    fn(line_no, line);
    if (nl == std::string_view::npos) break;
    text.remove_prefix(nl + 1);
    ++line_no;
  }
}

void check_not_empty(const TriangleMesh& mesh, const std::string& name) {
  if (mesh.triangles.empty()) fail(name, "no triangles");
}

std::uint32_t read_u32_le(const unsigned char* p) {
  return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) |
         (std::uint32_t{p[3]} << 24);
}

TriangleMesh parse_binary_stl(std::string_view bytes, const std::string& name) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::uint32_t count = read_u32_le(p + 80);
  TriangleMesh mesh;
  mesh.vertices.reserve(std::size_t{count} * 3);
  mesh.triangles.reserve(count);
  for (std::uint32_t t = 0; t < count; ++t) {
    const std::size_t base = 84 + std::size_t{t} * 50;
    std::array<std::int32_t, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      std::array<float, 3> v{};
      for (int c = 0; c < 3; ++c) {
        const std::size_t at = base + 12 + 12 * k + 4 * c;
        v[c] = std::bit_cast<float>(read_u32_le(p + at));
        if (!std::isfinite(v[c])) {
          fail(name, "byte " + std::to_string(at) + " (triangle " + std::to_string(t) +
                         "): non-finite vertex coordinate");
        }
      }
      tri[k] = static_cast<std::int32_t>(mesh.vertices.size());
      mesh.vertices.push_back(v);
    }
    mesh.triangles.push_back(tri);
  }
  check_not_empty(mesh, name);
  return mesh;
}

TriangleMesh parse_ascii_stl(std::string_view text, const std::string& name) {
  // States of the facet grammar; `vertex` lines are only valid inside `outer loop`.
  enum class State { kStart, kSolid, kFacet, kLoop, kEndLoop, kEnd };
  State state = State::kStart;
  TriangleMesh mesh;
  int corners = 0;
  std::size_t last_line = 0;
  for_each_line(text, [&](std::size_t line_no, std::string_view line) {
    last_line = line_no;
    Tokens tokens(line);
    std::string_view kw;
    if (!tokens.next(kw)) return;
    auto expect = [&](State want, const char* what) {
      if (state != want) fail_line(name, line_no, std::string("unexpected '") + what + "'");
    };
    if (kw == "solid") {
      expect(State::kStart, "solid");
      state = State::kSolid;
    } else if (kw == "facet") {
      expect(State::kSolid, "facet");
      std::string_view tok;
      if (!tokens.next(tok) || tok != "normal") fail_line(name, line_no, "expected 'facet normal'");
      state = State::kFacet;
    } else if (kw == "outer") {
      expect(State::kFacet, "outer loop");
      std::string_view tok;
      if (!tokens.next(tok) || tok != "loop") fail_line(name, line_no, "expected 'outer loop'");
      state = State::kLoop;
      corners = 0;
    } else if (kw == "vertex") {
      expect(State::kLoop, "vertex");
      if (corners == 3) fail_line(name, line_no, "more than 3 vertices in a facet");
      std::array<float, 3> v{};
      for (int c = 0; c < 3; ++c) {
        std::string_view tok;
        if (!tokens.next(tok)) fail_line(name, line_no, "vertex with fewer than 3 coordinates");
        v[c] = checked_coordinate(tok, name, line_no);
      }
      if (mesh.vertices.size() >=
          static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
        fail_line(name, line_no, "too many vertices");
      }
      mesh.vertices.push_back(v);
      ++corners;
    } else if (kw == "endloop") {
      expect(State::kLoop, "endloop");
      if (corners != 3)
        fail_line(name, line_no, "facet with " + std::to_string(corners) + " vertices (want 3)");
      const auto n = static_cast<std::int32_t>(mesh.vertices.size());
      mesh.triangles.push_back({n - 3, n - 2, n - 1});
      state = State::kEndLoop;
    } else if (kw == "endfacet") {
      expect(State::kEndLoop, "endfacet");
      state = State::kSolid;
    } else if (kw == "endsolid") {
      expect(State::kSolid, "endsolid");
      state = State::kEnd;
    } else {
      fail_line(name, line_no, "unknown ASCII STL keyword '" + std::string(kw) + "'");
    }
  });
  if (state != State::kEnd) {
    fail_line(name, last_line, "truncated ASCII STL (no 'endsolid' after the last facet)");
  }
  check_not_empty(mesh, name);
  return mesh;
}

// One OBJ face corner "i", "i/t", "i//n", "i/t/n" -> 0-based vertex index.
std::int32_t obj_corner(std::string_view tok, std::size_t vertex_count, const std::string& name,
                        std::size_t line) {
  const std::string_view idx = tok.substr(0, tok.find('/'));
  long long i = 0;
  const auto [ptr, ec] = std::from_chars(idx.data(), idx.data() + idx.size(), i);
  if (idx.empty() || ec != std::errc() || ptr != idx.data() + idx.size()) {
    fail_line(name, line, "bad face index '" + std::string(tok) + "'");
  }
  const long long n = static_cast<long long>(vertex_count);
  const long long resolved = i > 0 ? i - 1 : n + i;
  if (i == 0 || resolved < 0 || resolved >= n) {
    fail_line(name, line,
              "face index " + std::to_string(i) + " out of range (" + std::to_string(n) +
                  " vertices so far)");
  }
  return static_cast<std::int32_t>(resolved);
}

}  // namespace

double TriangleMesh::surface_area() const {
  double area = 0;
  for (const auto& t : triangles) {
    const auto& a = vertices[t[0]];
    const auto& b = vertices[t[1]];
    const auto& c = vertices[t[2]];
    const double u[3] = {double{b[0]} - a[0], double{b[1]} - a[1], double{b[2]} - a[2]};
    const double v[3] = {double{c[0]} - a[0], double{c[1]} - a[1], double{c[2]} - a[2]};
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                         u[0] * v[1] - u[1] * v[0]};
    area += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  }
  return area;
}

TriangleMesh parse_obj(std::string_view text, const std::string& name) {
  TriangleMesh mesh;
  std::vector<std::int32_t> corners;
  for_each_line(text, [&](std::size_t line_no, std::string_view line) {
    Tokens tokens(line);
    std::string_view kw;
    if (!tokens.next(kw)) return;
    if (kw == "v") {
      std::array<float, 3> v{};
      for (int c = 0; c < 3; ++c) {
        std::string_view tok;
        if (!tokens.next(tok)) fail_line(name, line_no, "vertex with fewer than 3 coordinates");
        v[c] = checked_coordinate(tok, name, line_no);
      }
      if (mesh.vertices.size() >=
          static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
        fail_line(name, line_no, "too many vertices");
      }
      mesh.vertices.push_back(v);
    } else if (kw == "f") {
      corners.clear();
      std::string_view tok;
      while (tokens.next(tok))
        corners.push_back(obj_corner(tok, mesh.vertices.size(), name, line_no));
      if (corners.size() < 3) {
        fail_line(name, line_no,
                  "face with " + std::to_string(corners.size()) + " corners (want >= 3)");
      }
      for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
        mesh.triangles.push_back({corners[0], corners[k], corners[k + 1]});
      }
    }
  });
  check_not_empty(mesh, name);
  return mesh;
}

TriangleMesh parse_stl(std::string_view bytes, const std::string& name) {
  if (bytes.size() >= 84) {
    const std::uint32_t count =
        read_u32_le(reinterpret_cast<const unsigned char*>(bytes.data()) + 80);
    if (bytes.size() == 84 + std::size_t{count} * 50) return parse_binary_stl(bytes, name);
  }
  // Not a well-sized binary file: it must be ASCII.
  std::string_view head = bytes.substr(0, 256);
  Tokens tokens(head.substr(0, head.find('\n')));
  std::string_view first;
  if (!tokens.next(first) || first != "solid") {
    if (bytes.size() >= 84) {
      const std::uint32_t count =
          read_u32_le(reinterpret_cast<const unsigned char*>(bytes.data()) + 80);
      fail(name, "binary STL size mismatch: header says " + std::to_string(count) + " triangles (" +
                     std::to_string(84 + std::size_t{count} * 50) + " bytes), file has " +
                     std::to_string(bytes.size()) + " bytes");
    }
    fail(name, "neither binary STL (" + std::to_string(bytes.size()) +
                   " bytes < 84-byte header) nor ASCII STL (no leading 'solid')");
  }
  return parse_ascii_stl(bytes, name);
}

void scale_mesh(TriangleMesh& mesh, const std::array<double, 3>& scale, const std::string& name) {
  for (double s : scale) {
    if (!std::isfinite(s) || s == 0.0) {
      std::ostringstream os;
      os << "scale (" << scale[0] << ", " << scale[1] << ", " << scale[2]
         << ") must be finite and non-zero";
      fail(name, os.str());
    }
  }
  if (scale[0] == 1.0 && scale[1] == 1.0 && scale[2] == 1.0) return;
  for (auto& v : mesh.vertices) {
    for (int c = 0; c < 3; ++c) {
      v[c] = static_cast<float>(v[c] * scale[c]);
      if (!std::isfinite(v[c])) fail(name, "a vertex is not finite after scaling");
    }
  }
  // A mirroring scale (odd number of negative factors) flips the winding; restore it.
  if ((scale[0] < 0) != ((scale[1] < 0) != (scale[2] < 0))) {
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  }
}

TriangleMesh load_mesh_file(const std::string& path, const std::array<double, 3>& scale) {
  const std::size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != "obj" && ext != "stl") {
    fail(path, "unsupported mesh format '." + ext + "' (want .obj or .stl)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) fail(path, "cannot read");
  if (static_cast<std::size_t>(size) > kMaxMeshFileBytes) {
    fail(path, std::to_string(size) + " bytes is over the " + std::to_string(kMaxMeshFileBytes) +
                   "-byte limit");
  }
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.seekg(0);
  in.read(bytes.data(), size);
  if (!in) fail(path, "read error");
  TriangleMesh mesh = ext == "obj" ? parse_obj(bytes, path) : parse_stl(bytes, path);
  scale_mesh(mesh, scale, path);
  return mesh;
}

}  // namespace gendp
