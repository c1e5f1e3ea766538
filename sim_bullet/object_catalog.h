#pragma once
// The twin's fixed object catalog: per category a train and a disjoint test set of
// procedural instances, plus imported OBJ instances.
//
//   category   train  test   ids
//   mug          8     4     mug_train_00 .. mug_train_07, mug_test_00 .. mug_test_03
//   pencil       4     2     pencil_train_00 .., pencil_test_00 ..
//   sharpener    2     1     sharpener_train_00 .., sharpener_test_00
//   mug_tree     1     1     mug_tree_train_00, mug_tree_test_00
//
// Instance parameters come from fixed formulas over Philox4x32 integers (kernels/philox.h),
// so an id always builds the same instance on every platform. Train and test instances are
// drawn from the same ranges but never share an id or a parameter set (the test checks
// geometry and appearance differ).
//
// Usage (the physics engineer):
//   ObjectCatalog catalog;
//   ObjectInstance mug = catalog.make("mug_train_03");
//   // render: scene.objects.push_back({&mug.mesh, world_from_mug, instance_label});
//   // physics: one btConvexHullShape per mug.physics.pieces[i] in a btCompoundShape,
//   //          mass mug.physics.mass_kg; oracle: mug.mug->handle_grasp etc.
#include <cstdint>
#include <string>
#include <vector>

#include "sim_bullet/mug_model.h"
#include "sim_bullet/mug_tree_model.h"
#include "sim_bullet/object_instance.h"
#include "sim_bullet/pencil_model.h"
#include "sim_bullet/sharpener_model.h"

namespace gendp::sim {

class ObjectCatalog {
 public:
  ObjectCatalog();

  // Ids of one category and split, in index order (empty for kExtra unless imported).
  std::vector<std::string> ids(Category category, Split split) const;
  std::vector<std::string> all_ids() const;
  bool contains(const std::string& id) const;
  // The instance label every renderer of the twin gives this instance (1 + its catalog
  // index, stable because the catalog is fixed): the twin-parts backbone's per-instance
  // appearance component is keyed by it, so unseen instances really look different.
  // InitError for an unknown id.
  std::uint16_t instance_label(const std::string& id) const;
  // Builds the instance (mesh, physics, key frames). Throws InitError for an unknown id
  // (the message lists the category's known ids).
  ObjectInstance make(const std::string& id) const;

  // The parameters behind a procedural id (InitError if unknown or of another category).
  MugParams mug_params(const std::string& id) const;
  PencilParams pencil_params(const std::string& id) const;
  SharpenerParams sharpener_params(const std::string& id) const;
  MugTreeParams mug_tree_params(const std::string& id) const;

  // Adds an imported OBJ as an extra instance (split kExtra) under `id`; see import_obj.
  void add_obj(const std::string& id, Category category, const std::string& obj_path,
               const std::string& labels_path, double mass_kg = 0.2);

 private:
  struct Entry {
    std::string id;
    Category category;
    Split split;
    int index;  // into the category's parameter table, or the imported list
  };
  const Entry& entry(const std::string& id) const;
  std::vector<Entry> entries_;
  std::vector<MugParams> mugs_;
  std::vector<PencilParams> pencils_;
  std::vector<SharpenerParams> sharpeners_;
  std::vector<MugTreeParams> trees_;
  std::vector<ObjectInstance> imported_;
};

// Reads a Wavefront OBJ (v, f with 3+ vertices fanned into triangles, negative/relative
// indices, v/vt/vn forms; g/o start a group; other lines ignored) and a part-label file:
//   - one part per line (a PartId name such as "mug_handle" or its number), one line per
//     face in file order; or
//   - lines "group <name> <part>" mapping OBJ groups to parts.
//   '#' starts a comment; blank lines are ignored.
// Mugs get their key frames from the labels (handle centre = centroid of handle vertices,
// grasp = handle vertex farthest from the body axis, body/bottom/rim from the body
// vertices; the mesh must be in the mug object frame of object_instance.h); pencils from
// the tip/eraser vertices (tip = tip vertex farthest from the centroid); other categories
// are rejected. Physics: one convex piece per part (the hull of its vertices).
// Every problem throws InitError naming the file and line (unreadable file, bad number,
// index out of range, a face with < 3 vertices, a label count that differs from the face
// count, an unknown part or group, no faces, a required part missing).
ObjectInstance import_obj(const std::string& obj_path, const std::string& labels_path,
                          Category category, double mass_kg = 0.2);

}  // namespace gendp::sim
