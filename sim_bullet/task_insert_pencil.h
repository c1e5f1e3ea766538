#pragma once
// Insert Pencil (spec §7): a pencil from the catalog lies on the table at a random position and
// yaw (so the tip can point anywhere); a fixed sharpener stands at (kSharpenerX, kSharpenerY)
// with its hole (a horizontal channel) facing the robot (-x). Success: the pencil's height
// (its object-frame origin, the centre of its axis) is > 0.05 m and |cos| of the xy-plane angle
// between the pencil axis and the hole axis is > 0.8.
//
// Randomisation (per seed, see Task): pencil centre uniform over x in [-0.15, 0.07],
// y in [-0.30, -0.08] (22 x 22 cm), yaw uniform in [-pi, pi), pencil instance uniform over the
// split (train: pencil_train_00..03, test: pencil_test_00..01); the sharpener is
// sharpener_<split>_00.
#include <Eigen/Geometry>

#include "sim_bullet/object_catalog.h"
#include "sim_bullet/task.h"

namespace gendp::sim {

class InsertPencilTask : public Task {
 public:
  explicit InsertPencilTask(const TaskConfig& config);
  const char* name() const override { return "insert_pencil"; }
  SpawnArea spawn_area() const override { return {-0.15, 0.07, -0.30, -0.08}; }
  std::vector<std::string> instances(const std::string& split) const override;
  bool success() const override;
  std::vector<std::pair<const ObjectInstance*, ObjectId>> objects() const override {
    return {{&pencil_, pencil_id_}, {&sharpener_, sharpener_id_}};
  }

  static constexpr double kSharpenerX = 0.12, kSharpenerY = 0.15;
  static constexpr double kSharpenerYaw = 3.14159265358979323846;

  const ObjectInstance& pencil() const { return pencil_; }
  const ObjectInstance& sharpener() const { return sharpener_; }
  ObjectId pencil_id() const { return pencil_id_; }
  ObjectId sharpener_id() const { return sharpener_id_; }
  Eigen::Isometry3d pencil_pose() const;
  Eigen::Isometry3d sharpener_pose() const;
  Eigen::Vector3d hole_axis_world() const;  // unit, pointing out of the hole

 protected:
  void build_objects(const TaskRandomization& r) override;

 private:
  ObjectCatalog catalog_;
  ObjectInstance pencil_, sharpener_;
  ObjectId pencil_id_ = -1, sharpener_id_ = -1;
};

}  // namespace gendp::sim
