#include "sim_bullet/object_catalog.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "core/init_error.h"
#include "kernels/philox.h"

namespace gendp::sim {
namespace {

constexpr int kMugTrain = 8, kMugTest = 4;
constexpr int kPencilTrain = 4, kPencilTest = 2;
constexpr int kSharpenerTrain = 2, kSharpenerTest = 1;
constexpr int kTreeTrain = 1, kTreeTest = 1;
// Every mug's handle loop leaves a clear vertical gap of kMinHandleGap (collision pieces)
// over a strip of half width kMinHandleGapHalfWidth: the thickest branch (5 mm radius) plus
// both shapes' 1 mm collision margins. Real mug handles have >= 30 mm finger openings.
constexpr double kMinHandleGap = 0.030, kMinHandleGapHalfWidth = 0.007;

// Distinct saturated colours; instance i of a category takes entry (i * step) % size.
constexpr std::array<std::array<std::uint8_t, 3>, 12> kPalette = {{{200, 40, 40},
                                                                   {40, 150, 60},
                                                                   {40, 80, 200},
                                                                   {230, 200, 40},
                                                                   {240, 240, 235},
                                                                   {30, 30, 35},
                                                                   {220, 110, 30},
                                                                   {130, 60, 170},
                                                                   {40, 180, 190},
                                                                   {230, 120, 160},
                                                                   {120, 90, 60},
                                                                   {150, 150, 155}}};

// Uniform draws in [lo, hi] from fixed Philox integers: element k of (seed = category tag,
// stream = instance index). (w >> 8) * 2^-24 is exact, the rest is double arithmetic.
class ParamDraw {
 public:
  ParamDraw(std::uint64_t tag, std::uint64_t instance) {
    kernels::philox_uint32(tag, instance, 0,
                           std::span<std::uint32_t>(words_.data(), words_.size()));
  }
  double uniform(double lo, double hi) {
    const double u = static_cast<double>(words_[next_++ % words_.size()] >> 8) * (1.0 / 16777216.0);
    return lo + (hi - lo) * u;
  }

 private:
  std::array<std::uint32_t, 32> words_{};
  std::size_t next_ = 0;
};

std::string make_id(Category c, Split s, int i) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%s_%02d", category_name(c), split_name(s), i);
  return buf;
}

MugParams mug_for(int i) {
  ParamDraw d(0x6D7567, static_cast<std::uint64_t>(i));
  MugParams p;
  p.body_radius = d.uniform(0.032, 0.046);
  p.height = d.uniform(0.075, 0.11);
  p.taper = d.uniform(-0.1, 0.25);
  p.wall = d.uniform(0.003, 0.006);
  p.bottom_thickness = d.uniform(0.006, 0.01);
  p.handle_shape = static_cast<HandleShape>(i % 3);
  p.handle_radius = d.uniform(0.0045, 0.0075);
  p.handle_reach = d.uniform(0.03, 0.045);
  p.handle_height = d.uniform(0.45, 0.58);
  const double zc = p.handle_height * p.height;
  const double span_max =
      std::min(2 * (p.height - p.handle_radius - zc), 2 * (zc - p.handle_radius)) - 0.002;
  p.handle_span = std::min(d.uniform(0.45, 0.7) * p.height, span_max);
  // A finger opening a mug tree's branch fits through with margin, measured in the collision
  // pieces: widen the loop (span first, then reach) in 2 mm steps until it is clear.
  for (int grow = 0;; ++grow) {
    const ObjectInstance m = make_mug(p);
    if (handle_gap(m.physics, m.mug->handle_centre[2], kMinHandleGapHalfWidth).height >=
        kMinHandleGap)
      break;
    if (grow > 40)
      throw InitError("object catalog: mug " + std::to_string(i) +
                      ": cannot open its handle to the minimum opening");
    if (p.handle_span + 0.002 <= span_max)
      p.handle_span += 0.002;
    else
      p.handle_reach += 0.002;
  }
  p.body_material.base = kPalette[(i * 5) % kPalette.size()];
  p.body_material.secondary = kPalette[(i * 5 + 4) % kPalette.size()];
  p.body_material.pattern = static_cast<Pattern>(i % 4);
  p.body_material.scale = static_cast<float>(d.uniform(0.008, 0.02));
  p.handle_colour = (i % 2) ? p.body_material.base : kPalette[(i * 5 + 7) % kPalette.size()];
  p.mass_kg = d.uniform(0.2, 0.35);
  return p;
}

PencilParams pencil_for(int i) {
  ParamDraw d(0x70656E63, static_cast<std::uint64_t>(i));
  PencilParams p;
  p.length = d.uniform(0.14, 0.19);
  p.radius = d.uniform(0.0035, 0.0048);
  p.hexagonal = (i % 2) == 0;
  p.tip_length = d.uniform(0.014, 0.022);
  p.eraser_length = d.uniform(0.008, 0.014);
  p.eraser_radius_ratio = d.uniform(0.85, 0.97);
  p.body_colour = kPalette[(i * 7 + 3) % kPalette.size()];
  p.eraser_colour = kPalette[(i * 7 + 9) % kPalette.size()];
  p.body_pattern = (i % 3 == 2) ? Pattern::kStripes : Pattern::kSolid;
  p.mass_kg = d.uniform(0.006, 0.01);
  return p;
}

SharpenerParams sharpener_for(int i) {
  ParamDraw d(0x73686172, static_cast<std::uint64_t>(i));
  SharpenerParams p;
  p.half_extents = {d.uniform(0.025, 0.035), d.uniform(0.028, 0.04), d.uniform(0.045, 0.055)};
  p.hole_radius = d.uniform(0.007, 0.01);
  p.hole_height = std::min(d.uniform(0.065, 0.08), 2 * p.half_extents[2] - p.hole_radius - 0.006);
  p.hole_depth = std::min(d.uniform(0.03, 0.045), 2 * p.half_extents[0] - 0.006);
  p.body_colour = kPalette[(i * 5 + 2) % kPalette.size()];
  p.mass_kg = d.uniform(0.25, 0.4);
  return p;
}

MugTreeParams tree_for(int i) {
  ParamDraw d(0x74726565, static_cast<std::uint64_t>(i));
  MugTreeParams p;
  p.branch_height = d.uniform(0.19, 0.23);
  p.branch_length = d.uniform(0.09, 0.12);
  p.branch_elevation_deg = d.uniform(20, 30);
  p.branch_radius = d.uniform(0.004, 0.005);  // 8 - 10 mm thick, like a real mug tree's
  p.colour = kPalette[(i * 3 + 10) % kPalette.size()];
  return p;
}

// ---- OBJ import -------------------------------------------------------------------------

[[noreturn]] void obj_fail(const std::string& file, std::size_t line, const std::string& what) {
  throw InitError(file + (line ? ":" + std::to_string(line) : std::string()) + ": " + what);
}

bool parse_double(const std::string& s, double* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool parse_index(const std::string& s, long long* out) {
  if (s.empty() || s.size() > 18) return false;
  std::size_t i = (s[0] == '-') ? 1 : 0;
  if (i == s.size()) return false;
  for (std::size_t k = i; k < s.size(); ++k)
    if (s[k] < '0' || s[k] > '9') return false;
  *out = std::stoll(s);
  return true;
}

std::ifstream open_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InitError(path + ": cannot open for reading");
  return in;
}

Vec3 centroid_of(const TriangleMesh& m, std::uint16_t part, std::size_t* count) {
  std::vector<char> used(m.vertex_count(), 0);
  for (std::size_t t = 0; t < m.triangle_count(); ++t)
    if (m.part[t] == part)
      for (auto v : m.triangles[t]) used[v] = 1;
  Vec3 c = {0, 0, 0};
  std::size_t n = 0;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v]) {
      for (int k = 0; k < 3; ++k) c[k] += m.positions[v][k];
      ++n;
    }
  if (n)
    for (auto& x : c) x /= static_cast<double>(n);
  *count = n;
  return c;
}

std::vector<Vec3> part_vertices(const TriangleMesh& m, std::uint16_t part) {
  std::vector<char> used(m.vertex_count(), 0);
  for (std::size_t t = 0; t < m.triangle_count(); ++t)
    if (m.part[t] == part)
      for (auto v : m.triangles[t]) used[v] = 1;
  std::vector<Vec3> out;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v]) out.push_back({m.positions[v][0], m.positions[v][1], m.positions[v][2]});
  return out;
}

}  // namespace

ObjectCatalog::ObjectCatalog() {
  auto add = [&](Category c, int train, int test) {
    for (int i = 0; i < train + test; ++i) {
      const Split s = i < train ? Split::kTrain : Split::kTest;
      entries_.push_back({make_id(c, s, i < train ? i : i - train), c, s, i});
    }
  };
  add(Category::kMug, kMugTrain, kMugTest);
  add(Category::kPencil, kPencilTrain, kPencilTest);
  add(Category::kSharpener, kSharpenerTrain, kSharpenerTest);
  add(Category::kMugTree, kTreeTrain, kTreeTest);
  for (int i = 0; i < kMugTrain + kMugTest; ++i) mugs_.push_back(mug_for(i));
  for (int i = 0; i < kPencilTrain + kPencilTest; ++i) pencils_.push_back(pencil_for(i));
  for (int i = 0; i < kSharpenerTrain + kSharpenerTest; ++i)
    sharpeners_.push_back(sharpener_for(i));
  for (int i = 0; i < kTreeTrain + kTreeTest; ++i) trees_.push_back(tree_for(i));
}

std::vector<std::string> ObjectCatalog::ids(Category category, Split split) const {
  std::vector<std::string> out;
  for (const auto& e : entries_)
    if (e.category == category && e.split == split) out.push_back(e.id);
  return out;
}

std::vector<std::string> ObjectCatalog::all_ids() const {
  std::vector<std::string> out;
  for (const auto& e : entries_) out.push_back(e.id);
  return out;
}

bool ObjectCatalog::contains(const std::string& id) const {
  return std::any_of(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.id == id; });
}

std::uint16_t ObjectCatalog::instance_label(const std::string& id) const {
  const Entry& e = entry(id);
  return static_cast<std::uint16_t>(1 + (&e - entries_.data()));
}

const ObjectCatalog::Entry& ObjectCatalog::entry(const std::string& id) const {
  for (const auto& e : entries_)
    if (e.id == id) return e;
  std::string known;
  for (const auto& e : entries_) known += (known.empty() ? "" : ", ") + e.id;
  throw InitError("object catalog: unknown instance '" + id + "' (known: " + known + ")");
}

MugParams ObjectCatalog::mug_params(const std::string& id) const {
  const Entry& e = entry(id);
  if (e.category != Category::kMug || e.split == Split::kExtra)
    throw InitError("object catalog: '" + id + "' is not a procedural mug");
  return mugs_[e.index];
}
PencilParams ObjectCatalog::pencil_params(const std::string& id) const {
  const Entry& e = entry(id);
  if (e.category != Category::kPencil || e.split == Split::kExtra)
    throw InitError("object catalog: '" + id + "' is not a procedural pencil");
  return pencils_[e.index];
}
SharpenerParams ObjectCatalog::sharpener_params(const std::string& id) const {
  const Entry& e = entry(id);
  if (e.category != Category::kSharpener || e.split == Split::kExtra)
    throw InitError("object catalog: '" + id + "' is not a procedural sharpener");
  return sharpeners_[e.index];
}
MugTreeParams ObjectCatalog::mug_tree_params(const std::string& id) const {
  const Entry& e = entry(id);
  if (e.category != Category::kMugTree || e.split == Split::kExtra)
    throw InitError("object catalog: '" + id + "' is not a procedural mug tree");
  return trees_[e.index];
}

ObjectInstance ObjectCatalog::make(const std::string& id) const {
  const Entry& e = entry(id);
  ObjectInstance inst;
  if (e.split == Split::kExtra) {
    inst = imported_[e.index];
  } else {
    switch (e.category) {
      case Category::kMug:
        inst = make_mug(mugs_[e.index]);
        break;
      case Category::kPencil:
        inst = make_pencil(pencils_[e.index]);
        break;
      case Category::kSharpener:
        inst = make_sharpener(sharpeners_[e.index]);
        break;
      case Category::kMugTree:
        inst = make_mug_tree(trees_[e.index]);
        break;
    }
  }
  inst.id = e.id;
  inst.category = e.category;
  inst.split = e.split;
  inst.catalog_index = static_cast<std::uint16_t>(&e - entries_.data() + 1);
  inst.mesh.validate("instance " + e.id);
  return inst;
}

void ObjectCatalog::add_obj(const std::string& id, Category category, const std::string& obj_path,
                            const std::string& labels_path, double mass_kg) {
  if (id.empty() || contains(id))
    throw InitError("object catalog: id '" + id + "' is empty or taken");
  imported_.push_back(import_obj(obj_path, labels_path, category, mass_kg));
  entries_.push_back({id, category, Split::kExtra, static_cast<int>(imported_.size() - 1)});
}

ObjectInstance import_obj(const std::string& obj_path, const std::string& labels_path,
                          Category category, double mass_kg) {
  if (category != Category::kMug && category != Category::kPencil)
    throw InitError(obj_path + ": OBJ import supports mugs and pencils only");
  if (!(mass_kg > 0) || !std::isfinite(mass_kg)) throw InitError(obj_path + ": mass must be > 0");
  TriangleMesh mesh;
  std::vector<std::string> face_group;  // per triangle
  std::vector<std::size_t> face_of_triangle;
  std::size_t faces = 0;
  {
    std::ifstream in = open_text(obj_path);
    std::string line, group = "default";
    std::size_t line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      if (line.size() > 4096) obj_fail(obj_path, line_no, "line longer than 4096 characters");
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      std::istringstream ls(line);
      std::string tag;
      if (!(ls >> tag)) continue;
      if (tag == "v") {
        std::array<float, 3> p{};
        for (int k = 0; k < 3; ++k) {
          std::string tok;
          double v = 0;
          if (!(ls >> tok) || !parse_double(tok, &v) || std::fabs(v) > 1e3)
            obj_fail(obj_path, line_no, "vertex needs 3 finite coordinates (|c| <= 1000 m)");
          p[k] = static_cast<float>(v);
        }
        mesh.positions.push_back(p);
      } else if (tag == "f") {
        std::vector<std::uint32_t> idx;
        std::string tok;
        while (ls >> tok) {
          const std::string first = tok.substr(0, tok.find('/'));
          long long i = 0;
          if (!parse_index(first, &i) || i == 0)
            obj_fail(obj_path, line_no, "bad face index '" + tok + "'");
          const long long n = static_cast<long long>(mesh.positions.size());
          const long long resolved = i > 0 ? i - 1 : n + i;
          if (resolved < 0 || resolved >= n)
            obj_fail(obj_path, line_no,
                     "face index " + std::to_string(i) + " out of range (" + std::to_string(n) +
                         " vertices so far)");
          idx.push_back(static_cast<std::uint32_t>(resolved));
        }
        if (idx.size() < 3) obj_fail(obj_path, line_no, "face with fewer than 3 vertices");
        for (std::size_t k = 1; k + 1 < idx.size(); ++k) {
          mesh.triangles.push_back({idx[0], idx[k], idx[k + 1]});
          face_group.push_back(group);
          face_of_triangle.push_back(faces);
        }
        ++faces;
      } else if (tag == "g" || tag == "o") {
        std::string name;
        group = (ls >> name) ? name : "default";
      }
    }
    if (faces == 0) obj_fail(obj_path, 0, "no faces");
  }
  // Labels.
  std::vector<std::uint16_t> face_part;
  std::map<std::string, std::uint16_t> group_part;
  {
    std::ifstream in = open_text(labels_path);
    std::string line;
    std::size_t line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      std::istringstream ls(line);
      std::string a, b, c, extra;
      if (!(ls >> a)) continue;
      std::uint16_t part = 0;
      if (a == "group") {
        if (!(ls >> b >> c) || (ls >> extra))
          obj_fail(labels_path, line_no, "expected 'group <name> <part>'");
        if (!parse_part(c, &part)) obj_fail(labels_path, line_no, "unknown part '" + c + "'");
        group_part[b] = part;
      } else {
        if (ls >> extra) obj_fail(labels_path, line_no, "expected one part per line");
        if (!parse_part(a, &part)) obj_fail(labels_path, line_no, "unknown part '" + a + "'");
        face_part.push_back(part);
      }
    }
    if (!face_part.empty() && !group_part.empty())
      obj_fail(labels_path, 0, "mixes per-face labels and group lines");
    if (face_part.empty() && group_part.empty()) obj_fail(labels_path, 0, "no labels");
    if (!face_part.empty() && face_part.size() != faces)
      obj_fail(labels_path, 0,
               std::to_string(face_part.size()) + " labels for " + std::to_string(faces) +
                   " faces in " + obj_path);
  }
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    if (!face_part.empty()) {
      mesh.part.push_back(face_part[face_of_triangle[t]]);
    } else {
      const auto it = group_part.find(face_group[t]);
      if (it == group_part.end())
        obj_fail(labels_path, 0, "no part for OBJ group '" + face_group[t] + "'");
      mesh.part.push_back(it->second);
    }
  }
  mesh.material.assign(mesh.triangle_count(), 0);
  ObjectInstance inst;
  inst.category = category;
  inst.split = Split::kExtra;
  std::vector<std::uint16_t> parts;
  std::vector<Material> mats;
  const std::vector<std::uint16_t> wanted =
      category == Category::kMug
          ? std::vector<std::uint16_t>{kPartMugBody, kPartMugHandle, kPartMugRim, kPartMugBottom}
          : std::vector<std::uint16_t>{kPartPencilBody, kPartPencilTip, kPartPencilEraser};
  for (std::size_t i = 0; i < wanted.size(); ++i) {
    Material m;
    m.base = kPalette[(i * 4 + 1) % kPalette.size()];
    parts.push_back(wanted[i]);
    mats.push_back(m);
  }
  paint_by_part(mesh, parts, mats);
  mesh.validate(obj_path);

  for (std::uint16_t part : wanted) {
    std::vector<Vec3> pts = part_vertices(mesh, part);
    if (!pts.empty()) inst.physics.pieces.push_back({std::move(pts)});
  }
  inst.physics.mass_kg = mass_kg;
  inst.physics.centre_of_mass = mesh_volume(mesh).centroid;
  const auto lo = mesh.min_corner();
  inst.physics.rest_height = -lo[2];

  std::size_t n = 0;
  if (category == Category::kMug) {
    MugKeyFrames kf;
    kf.handle_centre = centroid_of(mesh, kPartMugHandle, &n);
    if (!n) obj_fail(labels_path, 0, "a mug needs faces labelled mug_handle");
    const Vec3 body = centroid_of(mesh, kPartMugBody, &n);
    if (!n) obj_fail(labels_path, 0, "a mug needs faces labelled mug_body");
    const auto hi = mesh.max_corner();
    kf.body_centre = {body[0], body[1], (lo[2] + hi[2]) / 2};
    kf.bottom_centre = {body[0], body[1], lo[2]};
    kf.rim_centre = {body[0], body[1], hi[2]};
    kf.height = hi[2] - lo[2];
    // Approach horizontally from the handle's centroid towards the body axis; the grasp
    // point is the handle's outermost extent along that line.
    Vec3 approach = {body[0] - kf.handle_centre[0], body[1] - kf.handle_centre[1], 0};
    const double an = std::hypot(approach[0], approach[1]);
    if (!(an > 0)) obj_fail(labels_path, 0, "mug handle centroid lies on the body axis");
    approach = {approach[0] / an, approach[1] / an, 0};
    double extent = 0, far = 0;
    for (const Vec3& v : part_vertices(mesh, kPartMugHandle)) {
      extent = std::max(extent, -((v[0] - kf.handle_centre[0]) * approach[0] +
                                  (v[1] - kf.handle_centre[1]) * approach[1]));
      far = std::max(far, std::hypot(v[0] - body[0], v[1] - body[1]));
    }
    const Vec3 grasp = {kf.handle_centre[0] - extent * approach[0],
                        kf.handle_centre[1] - extent * approach[1], kf.handle_centre[2]};
    const Vec3 y = {approach[1], -approach[0], 0};  // closing axis: x (up) x y = approach
    kf.handle_grasp.r = {0, y[0], approach[0], 0, y[1], approach[1], 1, y[2], approach[2]};
    kf.handle_grasp.t = grasp;
    kf.handle_axis = y;
    double rsum = 0;
    std::size_t rn = 0;
    for (const Vec3& v : part_vertices(mesh, kPartMugBody)) {
      rsum += std::hypot(v[0] - body[0], v[1] - body[1]);
      ++rn;
    }
    kf.body_radius = rn ? rsum / rn : 0;
    kf.handle_opening = std::max(0.0, far - kf.body_radius) * 0.5;
    inst.mug = kf;
  } else {
    PencilKeyFrames kf;
    const Vec3 c = mesh_volume(mesh).centroid;
    const Vec3 tipc = centroid_of(mesh, kPartPencilTip, &n);
    if (!n) obj_fail(labels_path, 0, "a pencil needs faces labelled pencil_tip");
    const Vec3 erc = centroid_of(mesh, kPartPencilEraser, &n);
    if (!n) obj_fail(labels_path, 0, "a pencil needs faces labelled pencil_eraser");
    double far = -1;
    for (const Vec3& v : part_vertices(mesh, kPartPencilTip)) {
      const double d = std::hypot(v[0] - c[0], v[1] - c[1], v[2] - c[2]);
      if (d > far) far = d, kf.tip_point = v;
    }
    Vec3 axis = {tipc[0] - erc[0], tipc[1] - erc[1], tipc[2] - erc[2]};
    const double al = std::hypot(axis[0], axis[1], axis[2]);
    if (!(al > 0)) obj_fail(labels_path, 0, "pencil tip and eraser coincide");
    kf.tip_axis = {axis[0] / al, axis[1] / al, axis[2] / al};
    kf.eraser_point = erc;
    kf.grasp_centre = {(tipc[0] + erc[0]) / 2, (tipc[1] + erc[1]) / 2, (tipc[2] + erc[2]) / 2};
    kf.length = far * 2;
    kf.grasp_half_length = 0.25 * al;
    kf.radius = (mesh.max_corner()[2] - lo[2]) / 2;
    inst.pencil = kf;
  }
  inst.mesh = std::move(mesh);
  return inst;
}

}  // namespace gendp::sim
