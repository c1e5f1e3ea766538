#include "sim_bullet/object_instance.h"

#include <cstdlib>

namespace gendp::sim {
namespace {

constexpr const char* kPartNames[kPartCount] = {
    "none",       "mug_body",    "mug_handle",    "mug_rim",        "mug_bottom",
    "pencil_tip", "pencil_body", "pencil_eraser", "sharpener_hole", "sharpener_body",
    "tree_trunk", "tree_branch", "tree_base",     "table",          "robot"};

}  // namespace

const char* part_name(std::uint16_t part) {
  return part < kPartCount ? kPartNames[part] : nullptr;
}

bool parse_part(const std::string& text, std::uint16_t* part) {
  for (std::uint16_t i = 0; i < kPartCount; ++i)
    if (text == kPartNames[i]) {
      *part = i;
      return true;
    }
  if (text.empty() || text.size() > 5) return false;
  for (char c : text)
    if (c < '0' || c > '9') return false;
  const long v = std::strtol(text.c_str(), nullptr, 10);
  if (v >= kPartCount) return false;
  *part = static_cast<std::uint16_t>(v);
  return true;
}

const char* category_name(Category c) {
  switch (c) {
    case Category::kMug:
      return "mug";
    case Category::kMugTree:
      return "mug_tree";
    case Category::kPencil:
      return "pencil";
    case Category::kSharpener:
      return "sharpener";
  }
  return "unknown";
}

const char* split_name(Split s) {
  switch (s) {
    case Split::kTrain:
      return "train";
    case Split::kTest:
      return "test";
    case Split::kExtra:
      return "extra";
  }
  return "unknown";
}

void paint_by_part(TriangleMesh& mesh, const std::vector<std::uint16_t>& parts,
                   const std::vector<Material>& materials) {
  mesh.materials = materials;
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    mesh.material[t] = 0;
    for (std::size_t i = 0; i < parts.size(); ++i)
      if (mesh.part[t] == parts[i]) mesh.material[t] = static_cast<std::uint8_t>(i);
  }
}

ConvexPiece box_piece(const Vec3& c, const Vec3& h) {
  ConvexPiece p;
  for (int i = 0; i < 8; ++i)
    p.points.push_back({c[0] + ((i & 1) ? h[0] : -h[0]), c[1] + ((i & 2) ? h[1] : -h[1]),
                        c[2] + ((i & 4) ? h[2] : -h[2])});
  return p;
}

}  // namespace gendp::sim
