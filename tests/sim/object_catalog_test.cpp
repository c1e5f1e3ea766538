#include "sim_bullet/object_catalog.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "core/init_error.h"
#include "sim_bullet/camera_rig.h"
#include "sim_bullet/rasterizer.h"

namespace gendp::sim {
namespace {

const Category kAll[] = {Category::kMug, Category::kPencil, Category::kSharpener,
                         Category::kMugTree};

std::set<std::uint16_t> parts_of(const TriangleMesh& m) {
  return std::set<std::uint16_t>(m.part.begin(), m.part.end());
}

double dist(const Vec3& a, const Vec3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

TEST(ObjectCatalog, FixedDisjointTrainAndTestSets) {
  ObjectCatalog cat;
  const std::pair<Category, std::pair<int, int>> sizes[] = {{Category::kMug, {8, 4}},
                                                            {Category::kPencil, {4, 2}},
                                                            {Category::kSharpener, {2, 1}},
                                                            {Category::kMugTree, {1, 1}}};
  std::set<std::string> seen;
  for (const auto& [c, n] : sizes) {
    const auto train = cat.ids(c, Split::kTrain), test = cat.ids(c, Split::kTest);
    EXPECT_EQ(static_cast<int>(train.size()), n.first) << category_name(c);
    EXPECT_EQ(static_cast<int>(test.size()), n.second) << category_name(c);
    for (const auto& id : train) EXPECT_TRUE(seen.insert(id).second) << id;
    for (const auto& id : test) EXPECT_TRUE(seen.insert(id).second) << id;
    for (const auto& id : test) EXPECT_NE(id.find("_test_"), std::string::npos);
  }
  EXPECT_EQ(seen.size(), cat.all_ids().size());
  EXPECT_EQ(cat.ids(Category::kMug, Split::kTrain)[3], "mug_train_03");
  // No test mug or pencil shares its geometry with a train one.
  for (const auto& te : cat.ids(Category::kMug, Split::kTest))
    for (const auto& tr : cat.ids(Category::kMug, Split::kTrain)) {
      const MugParams a = cat.mug_params(te), b = cat.mug_params(tr);
      EXPECT_TRUE(a.body_radius != b.body_radius || a.height != b.height) << te << " " << tr;
    }
  for (const auto& te : cat.ids(Category::kPencil, Split::kTest))
    for (const auto& tr : cat.ids(Category::kPencil, Split::kTrain))
      EXPECT_NE(cat.pencil_params(te).length, cat.pencil_params(tr).length) << te << " " << tr;
}

TEST(ObjectCatalog, InstancesAreDeterministicAndDistinct) {
  ObjectCatalog a, b;
  std::set<std::uint16_t> indexes;
  for (const auto& id : a.all_ids()) {
    const ObjectInstance x = a.make(id), y = b.make(id);
    EXPECT_EQ(x.id, id);
    EXPECT_EQ(x.mesh.positions, y.mesh.positions) << id;
    EXPECT_EQ(x.mesh.triangles, y.mesh.triangles) << id;
    EXPECT_EQ(x.mesh.part, y.mesh.part) << id;
    EXPECT_EQ(x.catalog_index, y.catalog_index);
    EXPECT_TRUE(indexes.insert(x.catalog_index).second) << id;
    EXPECT_GT(x.catalog_index, 0);
  }
  // Mugs vary in shape and appearance.
  std::set<float> heights;
  std::set<std::array<std::uint8_t, 3>> colours;
  for (const auto& id : a.all_ids())
    if (a.make(id).category == Category::kMug) {
      heights.insert(a.make(id).mesh.max_corner()[2]);
      colours.insert(a.mug_params(id).body_material.base);
    }
  EXPECT_EQ(heights.size(), 12u);
  EXPECT_GE(colours.size(), 6u);
}

TEST(ObjectCatalog, EveryInstanceHasItsPartsAClosedMeshAndSanePhysics) {
  ObjectCatalog cat;
  for (const auto& id : cat.all_ids()) {
    const ObjectInstance inst = cat.make(id);
    SCOPED_TRACE(id);
    const auto parts = parts_of(inst.mesh);
    std::set<std::uint16_t> expected;
    switch (inst.category) {
      case Category::kMug:
        expected = {kPartMugBody, kPartMugHandle, kPartMugRim, kPartMugBottom};
        break;
      case Category::kPencil:
        expected = {kPartPencilTip, kPartPencilBody, kPartPencilEraser};
        break;
      case Category::kSharpener:
        expected = {kPartSharpenerHole, kPartSharpenerBody};
        break;
      case Category::kMugTree:
        expected = {kPartTreeTrunk, kPartTreeBranch, kPartTreeBase};
        break;
    }
    EXPECT_EQ(parts, expected);
    EXPECT_GT(mesh_volume(inst.mesh).volume, 0.0);  // closed pieces, outward faces
    const auto lo = inst.mesh.min_corner(), hi = inst.mesh.max_corner();
    const PhysicsDescription& ph = inst.physics;
    EXPECT_GT(ph.mass_kg, 0.0);
    EXPECT_GE(ph.pieces.size(), 1u);
    for (const ConvexPiece& piece : ph.pieces) {
      EXPECT_GE(piece.points.size(), 4u);
      for (const Vec3& p : piece.points)
        for (int k = 0; k < 3; ++k) {
          ASSERT_TRUE(std::isfinite(p[k]));
          EXPECT_GE(p[k], lo[k] - 2e-3);
          EXPECT_LE(p[k], hi[k] + 2e-3);
        }
    }
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(ph.centre_of_mass[k], lo[k]);
      EXPECT_LT(ph.centre_of_mass[k], hi[k]);
    }
    // Resting: the lowest point touches the table.
    EXPECT_NEAR(lo[2] + ph.rest_height, 0.0, 1e-4);
    EXPECT_EQ(inst.mug.has_value(), inst.category == Category::kMug);
    EXPECT_EQ(inst.pencil.has_value(), inst.category == Category::kPencil);
    EXPECT_EQ(inst.sharpener.has_value(), inst.category == Category::kSharpener);
    EXPECT_EQ(inst.tree.has_value(), inst.category == Category::kMugTree);
  }
}

TEST(ObjectCatalog, KeyFramesSitOnTheirParts) {
  ObjectCatalog cat;
  const ObjectInstance tree = cat.make("mug_tree_train_00");
  for (const auto& id : cat.all_ids()) {
    const ObjectInstance inst = cat.make(id);
    SCOPED_TRACE(id);
    const TriangleMesh& m = inst.mesh;
    auto nearest_part = [&](const Vec3& q) {
      double best = 1e9;
      std::uint16_t part = 0;
      for (std::size_t t = 0; t < m.triangle_count(); ++t)
        for (auto v : m.triangles[t]) {
          const auto& p = m.positions[v];
          const double d = dist(q, {p[0], p[1], p[2]});
          if (d < best) best = d, part = m.part[t];
        }
      return std::make_pair(best, part);
    };
    if (inst.mug) {
      const MugKeyFrames& k = *inst.mug;
      const MugParams p = cat.mug_params(id);
      // The grasp point is on the handle's centre line: the handle surface is one tube radius
      // away, and it is the handle's outermost point.
      const auto [d, part] = nearest_part(k.handle_grasp.t);
      EXPECT_EQ(part, kPartMugHandle);
      EXPECT_NEAR(d, p.handle_radius, 0.3 * p.handle_radius);
      EXPECT_NEAR(k.handle_grasp.t[0] + p.handle_radius, m.max_corner()[0], 1e-4);
      // Grasp frame is a rotation: approach (z) into the mug, closing (y) across the handle.
      EXPECT_NEAR(k.handle_grasp.r[2 * 3 + 0], 1.0, 1e-12);  // x axis = object +z
      EXPECT_NEAR(k.handle_grasp.r[0 * 3 + 2], -1.0, 1e-12);
      // The opening is clear of the body and wide enough for the tree's branch.
      const double rc = std::hypot(k.handle_centre[0], k.handle_centre[1]);
      EXPECT_GT(rc, p.body_radius * (1 + p.taper * k.handle_centre[2] / p.height));
      EXPECT_GT(k.handle_opening, 2.0 * tree.tree->branch_radius + 0.004);
      // In the collision pieces (what the physics collides with) the loop leaves a clear
      // vertical gap of >= 30 mm for the thickest branch (5 mm radius) plus both shapes'
      // 1 mm collision margins, near the handle's centre.
      if (inst.split != Split::kExtra) {
        const HandleGap gap = handle_gap(inst.physics, k.handle_centre[2], 0.005 + 0.002);
        ASSERT_TRUE(gap.found);
        EXPECT_GE(gap.height, 0.030);
        EXPECT_NEAR(gap.z, k.handle_centre[2], 0.01);
        EXPECT_LT(std::fabs(gap.x - k.handle_centre[0]), 0.015);
      }
      EXPECT_NEAR(k.rim_centre[2], m.max_corner()[2], 1e-4);
    }
    if (inst.pencil) {
      const PencilKeyFrames& k = *inst.pencil;
      EXPECT_NEAR(k.tip_point[0], m.max_corner()[0], 1e-5);
      EXPECT_NEAR(k.eraser_point[0], m.min_corner()[0], 1e-5);
      EXPECT_EQ(nearest_part(k.tip_point).second, kPartPencilTip);
      EXPECT_EQ(nearest_part(k.eraser_point).second, kPartPencilEraser);
      // The grasp region lies within the body-labelled section.
      float body_lo = 1e9f, body_hi = -1e9f;
      for (std::size_t t = 0; t < m.triangle_count(); ++t)
        if (m.part[t] == kPartPencilBody)
          for (auto v : m.triangles[t])
            body_lo = std::min(body_lo, m.positions[v][0]),
            body_hi = std::max(body_hi, m.positions[v][0]);
      EXPECT_GE(k.grasp_centre[0] - k.grasp_half_length, body_lo);
      EXPECT_LE(k.grasp_centre[0] + k.grasp_half_length, body_hi);
      EXPECT_GT(k.grasp_half_length, 0.02);
      EXPECT_NEAR(k.length, m.max_corner()[0] - m.min_corner()[0], 1e-5);
    }
    if (inst.sharpener) {
      const SharpenerKeyFrames& k = *inst.sharpener;
      EXPECT_NEAR(k.hole_position[0], m.max_corner()[0], 1e-5);
      // The channel is open in the physics pieces (all boxes here): points along the axis
      // from the opening to just short of the back wall are inside no piece.
      for (double s = 0.001; s < k.hole_depth - 0.001; s += 0.002) {
        const Vec3 q = {k.hole_position[0] - s * k.hole_axis[0], k.hole_position[1],
                        k.hole_position[2]};
        for (const ConvexPiece& piece : inst.physics.pieces) {
          Vec3 plo = piece.points[0], phi = piece.points[0];
          for (const Vec3& v : piece.points)
            for (int a = 0; a < 3; ++a)
              plo[a] = std::min(plo[a], v[a]), phi[a] = std::max(phi[a], v[a]);
          const bool inside = q[0] > plo[0] && q[0] < phi[0] && q[1] > plo[1] && q[1] < phi[1] &&
                              q[2] > plo[2] && q[2] < phi[2];
          EXPECT_FALSE(inside) << "channel blocked at depth " << s;
        }
      }
      // The hole is high enough for the success criterion (pencil height > 5 cm).
      EXPECT_GT(k.hole_position[2], 0.05);
    }
    if (inst.tree) {
      const TreeKeyFrames& k = *inst.tree;
      // A real mug tree's branch: 8 - 10 mm thick.
      EXPECT_GE(k.branch_radius, 0.004);
      EXPECT_LE(k.branch_radius, 0.005);
      EXPECT_EQ(nearest_part(k.branch_tip).second, kPartTreeBranch);
      EXPECT_GT(k.branch_tip[2], k.branch_root[2]);
      EXPECT_NEAR(dist(k.branch_direction, {0, 0, 0}), 1.0, 1e-12);
      // A hung mug ends in the success band (0.1, 0.3) m.
      EXPECT_GT(k.branch_tip[2], 0.12);
      EXPECT_LT(k.branch_tip[2], 0.3);
    }
  }
}

TEST(ObjectCatalog, RenderedInstancesShowTheirPartLabels) {
  ObjectCatalog cat;
  const auto cams = make_camera_rig();
  Rasterizer raster({});
  RenderedView view(240, 320);
  for (const auto& id : cat.all_ids()) {
    const ObjectInstance inst = cat.make(id);
    std::set<std::uint16_t> seen;
    // Turn the object so its key part faces each camera in turn.
    for (int yaw = 0; yaw < 8; ++yaw) {
      Scene scene;
      scene.objects.push_back(
          {&inst.mesh,
           RigidTransform::from_yaw(yaw * M_PI / 4, {0.0, 0.1, inst.physics.rest_height}), 7});
      for (const CameraModel& cam : cams) {
        raster.render(scene, cam, Lighting{}, view.outputs());
        for (std::size_t i = 0; i < view.part.size(); ++i) {
          if (view.part[i]) seen.insert(view.part[i]);
          ASSERT_EQ(view.part[i] != 0, view.instance[i] == 7);
        }
      }
    }
    EXPECT_EQ(seen, parts_of(inst.mesh)) << id;
  }
}

TEST(ObjectCatalog, UnknownIdNamesTheKnownOnes) {
  ObjectCatalog cat;
  try {
    cat.make("mug_train_99");
    FAIL();
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("mug_train_99"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("mug_test_03"), std::string::npos);
  }
  EXPECT_THROW(cat.mug_params("pencil_train_00"), InitError);
  MugParams bad;
  bad.handle_reach = 0.001;
  EXPECT_THROW(make_mug(bad), InitError);
  PencilParams badp;
  badp.length = -1;
  EXPECT_THROW(make_pencil(badp), InitError);
}

// ---- OBJ import ------------------------------------------------------------------------

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path = std::filesystem::temp_directory_path() /
           ("gendp_obj_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++));
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::string write(const std::string& name, const std::string& text) const {
    const auto p = (path / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
};

// A box mug body (8 cm cube, bottom at z = 0) and a box handle on +x, as OBJ text.
std::string box_obj(const std::string& group, double cx, double cz, double h, int base) {
  std::string s = "g " + group + "\n";
  char buf[128];
  for (int i = 0; i < 8; ++i) {
    std::snprintf(buf, sizeof buf, "v %g %g %g\n", cx + ((i & 1) ? h : -h), (i & 2) ? h : -h,
                  cz + ((i & 4) ? h : -h));
    s += buf;
  }
  const int f[6][4] = {{1, 3, 7, 5}, {0, 4, 6, 2}, {2, 6, 7, 3},
                       {0, 1, 5, 4}, {4, 5, 7, 6}, {0, 2, 3, 1}};
  for (const auto& q : f) {
    std::snprintf(buf, sizeof buf, "f %d/1/1 %d %d %d\n", base + q[0] + 1, base + q[1] + 1,
                  base + q[2] + 1, base + q[3] + 1);
    s += buf;
  }
  return s;
}

TEST(ObjImport, GroupLabelsGiveAMugWithKeyFrames) {
  TempDir dir;
  const std::string obj = dir.write("mug.obj", "# test mug\n" + box_obj("body", 0, 0.04, 0.04, 0) +
                                                   box_obj("handle", 0.06, 0.04, 0.01, 8));
  const std::string labels = dir.write("mug.labels", "group body mug_body\ngroup handle 2\n");
  ObjectCatalog cat;
  cat.add_obj("mug_extra_00", Category::kMug, obj, labels, 0.3);
  EXPECT_EQ(cat.ids(Category::kMug, Split::kExtra), std::vector<std::string>{"mug_extra_00"});
  const ObjectInstance inst = cat.make("mug_extra_00");
  EXPECT_EQ(inst.split, Split::kExtra);
  EXPECT_EQ(inst.mesh.triangle_count(), 24u);
  EXPECT_EQ(parts_of(inst.mesh), (std::set<std::uint16_t>{kPartMugBody, kPartMugHandle}));
  ASSERT_TRUE(inst.mug);
  EXPECT_NEAR(inst.mug->handle_centre[0], 0.06, 1e-6);
  EXPECT_NEAR(inst.mug->handle_grasp.t[0], 0.07, 1e-6);
  EXPECT_NEAR(inst.mug->height, 0.08, 1e-6);
  EXPECT_NEAR(inst.mug->handle_grasp.r[0 * 3 + 2], -1.0, 1e-9);  // approach -x
  EXPECT_NEAR(inst.mug->handle_grasp.r[1 * 3 + 1], 1.0, 1e-9);   // closing along y
  EXPECT_EQ(inst.physics.pieces.size(), 2u);
  EXPECT_NEAR(mesh_volume(inst.mesh).volume, 0.08 * 0.08 * 0.08 + 0.02 * 0.02 * 0.02, 1e-9);
  EXPECT_THROW(cat.add_obj("mug_extra_00", Category::kMug, obj, labels), InitError);  // id taken
}

TEST(ObjImport, PerFaceLabelsAndNegativeIndices) {
  TempDir dir;
  const std::string obj = dir.write(
      "p.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf -4 -2 -3\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  const std::string labels =
      dir.write("p.labels", "pencil_tip\npencil_body # comment\n\npencil_eraser\npencil_body\n");
  const ObjectInstance inst = import_obj(obj, labels, Category::kPencil);
  EXPECT_EQ(inst.mesh.part, (std::vector<std::uint16_t>{kPartPencilTip, kPartPencilBody,
                                                        kPartPencilEraser, kPartPencilBody}));
  ASSERT_TRUE(inst.pencil);
}

void expect_error(const std::string& obj, const std::string& labels, const std::string& needle) {
  try {
    import_obj(obj, labels, Category::kMug);
    ADD_FAILURE() << "expected InitError containing '" << needle << "'";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(ObjImport, BadInputsNameTheFileAndLine) {
  TempDir dir;
  const std::string good =
      box_obj("body", 0, 0.04, 0.04, 0) + box_obj("handle", 0.06, 0.04, 0.01, 8);
  const std::string obj = dir.write("m.obj", good);
  const std::string labels =
      dir.write("m.labels", "group body mug_body\ngroup handle mug_handle\n");
  expect_error(dir.path / "missing.obj", labels, "missing.obj: cannot open");
  expect_error(dir.write("a.obj", "v 0 0 nan\n"), labels, "a.obj:1");
  expect_error(dir.write("b.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n"), labels,
               "b.obj:3: face index 3 out of range");
  expect_error(dir.write("c.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2\n"), labels,
               "c.obj:4: face with fewer");
  expect_error(dir.write("d.obj", "v 0 0 0\n"), labels, "d.obj: no faces");
  expect_error(dir.write("e.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 x 3\n"), labels,
               "bad face index 'x'");
  expect_error(obj, dir.write("l1.labels", "group body mug_spout\n"),
               "l1.labels:1: unknown part 'mug_spout'");
  expect_error(obj, dir.write("l2.labels", "group body mug_body\n"),
               "no part for OBJ group 'handle'");
  expect_error(obj, dir.write("l3.labels", "mug_body\nmug_body\n"), "2 labels for 12 faces");
  expect_error(obj, dir.write("l4.labels", "group body mug_body\ngroup handle mug_body\n"),
               "needs faces labelled mug_handle");
  expect_error(obj, dir.write("l5.labels", "# nothing\n"), "no labels");
  expect_error(obj, dir.write("l6.labels", "group body\n"), "l6.labels:1: expected 'group");
  EXPECT_THROW(import_obj(obj, labels, Category::kSharpener), InitError);
}

TEST(ObjImport, TruncatedAndCorruptedFilesFailCleanly) {
  TempDir dir;
  const std::string good =
      box_obj("body", 0, 0.04, 0.04, 0) + box_obj("handle", 0.06, 0.04, 0.01, 8);
  const std::string labels =
      dir.write("m.labels", "group body mug_body\ngroup handle mug_handle\n");
  int ok = 0, rejected = 0;
  for (std::size_t cut = 0; cut < good.size(); cut += 7) {
    const std::string obj = dir.write("t.obj", good.substr(0, cut));
    try {
      const ObjectInstance inst = import_obj(obj, labels, Category::kMug);
      inst.mesh.validate("reimport");
      ++ok;
    } catch (const InitError&) {
      ++rejected;
    }
  }
  std::uint32_t state = 12345;
  for (int trial = 0; trial < 300; ++trial) {
    std::string bad = good;
    for (int k = 0; k < 3; ++k) {
      state = state * 1664525u + 1013904223u;
      bad[state % bad.size()] = static_cast<char>(state >> 24);
    }
    const std::string obj = dir.write("f.obj", bad);
    try {
      const ObjectInstance inst = import_obj(obj, labels, Category::kMug);
      inst.mesh.validate("reimport");
      ++ok;
    } catch (const InitError&) {
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_GT(ok, 0);
}

}  // namespace
}  // namespace gendp::sim
