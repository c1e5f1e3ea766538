#pragma once
// Hang Mug (spec §7): a mug from the catalog stands upright on the table at a random position
// and yaw; a fixed mug tree stands at kTreePosition with its branch pointing towards the robot
// (-x). Success: the mug's height (its object-frame origin, the bottom centre) is in
// (0.1, 0.3) m and its xy distance to the holder (the tree's origin, i.e. the holder object's
// pose, as the authors' simulation measures it) is < 0.1 m.
//
// Randomisation (per seed, see Task): mug bottom centre uniform over x in [-0.15, 0.07],
// y in [-0.30, -0.08] (22 x 22 cm), yaw uniform in [3 pi / 4, 5 pi / 4) (the handle, +x in the
// mug frame, towards the robot's base +-45 degrees; TaskConfig::object_yaw "full": [-pi, pi)),
// mug instance uniform over the split (train: mug_train_00..07, test: mug_test_00..03); the
// tree is mug_tree_<split>_00.
//
// The yaw window is the authors' protocol: their simulation (GenDP's sapien_env hang_mug_env.py)
// draws each mug's yaw from a 90-degree range, set per mug (e.g. [0.75 pi, 1.25 pi)). Where
// their window points the handle is not known here; towards the robot is the guess if their
// meshes, like these, have the handle on +x and their robot stands at -x as this one does.
// The hang needs a quarter turn of the mug +-45 degrees, never the half turn whose two ways
// round end in the same hand pose (README, "Hang Mug's yaw window").
#include <Eigen/Geometry>

#include "sim_bullet/object_catalog.h"
#include "sim_bullet/task.h"

namespace gendp::sim {

class HangMugTask : public Task {
 public:
  explicit HangMugTask(const TaskConfig& config);
  const char* name() const override { return "hang_mug"; }
  SpawnArea spawn_area() const override { return {-0.15, 0.07, -0.30, -0.08}; }
  YawRange default_yaw_range() const override {
    return {0.75 * 3.14159265358979323846, 1.25 * 3.14159265358979323846};
  }
  std::vector<std::string> instances(const std::string& split) const override;
  bool success() const override;
  std::vector<std::pair<const ObjectInstance*, ObjectId>> objects() const override {
    return {{&mug_, mug_id_}, {&tree_, tree_id_}};
  }

  static constexpr double kTreeX = 0.05, kTreeY = 0.22, kTreeYaw = 3.14159265358979323846;

  const ObjectInstance& mug() const { return mug_; }
  const ObjectInstance& tree() const { return tree_; }
  ObjectId mug_id() const { return mug_id_; }
  ObjectId tree_id() const { return tree_id_; }
  Eigen::Isometry3d mug_pose() const;   // world <- mug object frame
  Eigen::Isometry3d tree_pose() const;  // world <- tree object frame
  Eigen::Vector3d holder_position() const { return tree_pose().translation(); }

 protected:
  void build_objects(const TaskRandomization& r) override;

 private:
  ObjectCatalog catalog_;
  ObjectInstance mug_, tree_;
  ObjectId mug_id_ = -1, tree_id_ = -1;
};

// Catalog physics description -> Bullet compound description.
RigidSpec rigid_spec(const PhysicsDescription& physics, bool is_static);
Eigen::Isometry3d to_isometry(const BodyPose& pose);
BodyPose to_body_pose(const Eigen::Isometry3d& t);

}  // namespace gendp::sim
