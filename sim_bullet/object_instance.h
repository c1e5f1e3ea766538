#pragma once
// One object instance of the twin: its render mesh (with part labels), its physics
// description (for building Bullet bodies) and the key frames the oracle policies need.
//
// Conventions (all in the OBJECT frame, metres, right-handed, z up when resting):
//   mug:       origin at the centre of the bottom face, z up, handle towards +x (handle in
//              the xz-plane), rests with the origin on the table (rest_height = 0).
//   pencil:    origin at the centre of the pencil axis, axis along x, tip at +x; rests
//              with the origin at z = rest_height (radius, or the hexagon's apothem with a
//              flat face down).
//   sharpener: origin at the centre of the bottom face, z up; the hole is a horizontal
//              channel opening on the +x face; rest_height = 0.
//   mug tree:  origin at the centre of the base's bottom face, z up, the branch leaves the
//              trunk towards +x and upwards; rest_height = 0.
// To place an object: world_from_object = RigidTransform::from_yaw(yaw, {x, y, rest_height}).
//
// Physics description (what the physics engineer builds a btCompoundShape from):
//   pieces: convex pieces, each the convex hull of its points (object frame; build each as a
//           btConvexHullShape with an identity local transform). Together they approximate
//           the object's volume, keeping the mug's cavity and handle opening and the
//           sharpener's channel open, so hanging and inserting work by contact.
//   mass_kg, centre_of_mass (object frame; use it as the compound's principal frame shift),
//   friction (suggested).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sim_bullet/triangle_mesh.h"

namespace gendp::sim {

// Global part ids used in the rendered part image (0 = nothing / background).
enum PartId : std::uint16_t {
  kPartNone = 0,
  kPartMugBody = 1,
  kPartMugHandle = 2,
  kPartMugRim = 3,  // rim / top band
  kPartMugBottom = 4,
  kPartPencilTip = 5,
  kPartPencilBody = 6,
  kPartPencilEraser = 7,
  kPartSharpenerHole = 8,
  kPartSharpenerBody = 9,
  kPartTreeTrunk = 10,
  kPartTreeBranch = 11,
  kPartTreeBase = 12,
  kPartTable = 13,
  kPartRobot = 14,
  kPartCount = 15,
};
// "mug_handle", ...; nullptr for an unknown id.
const char* part_name(std::uint16_t part);
// Inverse of part_name; also accepts decimal ids. Returns false if unknown.
bool parse_part(const std::string& text, std::uint16_t* part);

enum class Category : std::uint8_t { kMug = 0, kMugTree, kPencil, kSharpener };
const char* category_name(Category c);  // "mug", "mug_tree", "pencil", "sharpener"

enum class Split : std::uint8_t { kTrain = 0, kTest, kExtra };  // kExtra: imported OBJ
const char* split_name(Split s);                                // "train", "test", "extra"

struct ConvexPiece {
  std::vector<Vec3> points;  // object frame; the piece is their convex hull
};

struct PhysicsDescription {
  std::vector<ConvexPiece> pieces;
  double mass_kg = 0.1;
  Vec3 centre_of_mass = {0, 0, 0};
  double friction = 0.8;
  double rest_height = 0.0;  // z of the object origin when resting upright on z = 0
};

struct MugKeyFrames {
  // Grasp frame on the handle's outer midpoint (on the tube's centre line):
  //   z axis = approach direction (into the handle, object -x),
  //   y axis = finger closing direction (object y, across the handle's thickness),
  //   x axis = along the handle (object +z).
  RigidTransform handle_grasp;
  Vec3 handle_centre;      // centre of the handle's opening (what goes onto the branch)
  Vec3 handle_axis;        // unit normal of the handle plane (object y): the branch's direction
  Vec3 body_centre;        // centre of the body's volume
  Vec3 bottom_centre;      // centre of the bottom face (= origin for procedural mugs)
  Vec3 rim_centre;         // centre of the opening at the top
  double body_radius = 0;  // mean outer radius
  double height = 0;
  double handle_opening = 0;  // clear inner size of the handle loop (m)
};

struct PencilKeyFrames {
  Vec3 tip_point;                // the graphite point
  Vec3 tip_axis;                 // unit, from the eraser end towards the tip (object +x)
  Vec3 eraser_point;             // centre of the eraser's end face
  Vec3 grasp_centre;             // middle of the graspable body section
  double grasp_half_length = 0;  // graspable body extends +-this along tip_axis
  double radius = 0;             // body radius (circumradius for hexagonal)
  double length = 0;
};

struct SharpenerKeyFrames {
  Vec3 hole_position;      // centre of the hole's opening on the +x face
  Vec3 hole_axis;          // unit, pointing OUT of the hole (object +x): insert along -hole_axis
  double hole_radius = 0;  // half the channel's clear width
  double hole_depth = 0;   // channel length from the opening to the back wall
};

struct TreeKeyFrames {
  Vec3 branch_root;       // where the branch's centre line leaves the trunk surface
  Vec3 branch_tip;        // end of the branch's centre line
  Vec3 branch_direction;  // unit, root -> tip
  double branch_radius = 0;
  double trunk_radius = 0, trunk_height = 0;
};

struct ObjectInstance {
  std::string id;  // e.g. "mug_train_03"; unique across the catalog
  Category category = Category::kMug;
  Split split = Split::kTrain;
  std::uint16_t catalog_index = 0;  // unique small integer per catalog instance
  TriangleMesh mesh;                // render mesh, object frame, parts from PartId
  PhysicsDescription physics;
  // Exactly the one matching `category` is set.
  std::optional<MugKeyFrames> mug;
  std::optional<PencilKeyFrames> pencil;
  std::optional<SharpenerKeyFrames> sharpener;
  std::optional<TreeKeyFrames> tree;
};

// Shared helpers for the models.
// Sets every triangle's material by its part label: materials[i] is used for parts[i];
// parts not listed get material 0.
void paint_by_part(TriangleMesh& mesh, const std::vector<std::uint16_t>& parts,
                   const std::vector<Material>& materials);
// The 8 corners of an axis-aligned box centred at `centre` (a convex piece).
ConvexPiece box_piece(const Vec3& centre, const Vec3& half_extents);

}  // namespace gendp::sim
