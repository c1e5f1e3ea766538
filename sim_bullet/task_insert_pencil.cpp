#include "sim_bullet/task_insert_pencil.h"

#include <cmath>

#include "sim_bullet/task_hang_mug.h"

namespace gendp::sim {

namespace {

BodyPose yaw_pose(double x, double y, double z, double yaw) {
  BodyPose p;
  p.position = {x, y, z};
  p.orientation_xyzw = {0.0, 0.0, std::sin(yaw / 2), std::cos(yaw / 2)};
  return p;
}

Eigen::Vector3d vec(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

}  // namespace

InsertPencilTask::InsertPencilTask(const TaskConfig& config) : Task(config) {}

std::vector<std::string> InsertPencilTask::instances(const std::string& split) const {
  return catalog_.ids(Category::kPencil, split == "test" ? Split::kTest : Split::kTrain);
}

void InsertPencilTask::build_objects(const TaskRandomization& r) {
  pencil_ = catalog_.make(r.instance);
  sharpener_ =
      catalog_.make(config().fixture == "test" ? "sharpener_test_00" : "sharpener_train_00");
  sharpener_id_ = scene().add_object(
      "sharpener", rigid_spec(sharpener_.physics, true),
      yaw_pose(kSharpenerX, kSharpenerY, sharpener_.physics.rest_height, kSharpenerYaw));
  // One hull for the whole pencil (the eraser is only slightly thinner than the body): two
  // touching hulls resting on the table pumped energy into rolling in the single-precision
  // solver (measured: a pencil at rest rolled off the table within 3 s at some yaws).
  RigidSpec pencil_spec = rigid_spec(pencil_.physics, false);
  for (std::size_t i = 1; i < pencil_spec.pieces.size(); ++i) {
    auto& pts = pencil_spec.pieces[0].points;
    pts.insert(pts.end(), pencil_spec.pieces[i].points.begin(), pencil_spec.pieces[i].points.end());
  }
  pencil_spec.pieces.resize(1);
  // Rolling / spinning friction: the thin hull still started rolling at rest at some yaws.
  pencil_spec.rolling_friction = 0.01;
  pencil_spec.spinning_friction = 0.005;
  pencil_id_ = scene().add_object(
      "pencil", pencil_spec,
      yaw_pose(r.object_xy[0], r.object_xy[1], pencil_.physics.rest_height, r.object_yaw));
}

Eigen::Isometry3d InsertPencilTask::pencil_pose() const {
  return to_isometry(scene().pose(pencil_id_));
}
Eigen::Isometry3d InsertPencilTask::sharpener_pose() const {
  return to_isometry(scene().pose(sharpener_id_));
}

Eigen::Vector3d InsertPencilTask::hole_axis_world() const {
  return sharpener_pose().linear() * vec(sharpener_.sharpener->hole_axis);
}

bool InsertPencilTask::success() const {
  const Eigen::Isometry3d p = pencil_pose();
  return insert_pencil_success(p.translation(), p.linear() * vec(pencil_.pencil->tip_axis),
                               hole_axis_world());
}

}  // namespace gendp::sim
