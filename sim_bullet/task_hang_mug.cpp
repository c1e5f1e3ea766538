#include "sim_bullet/task_hang_mug.h"

#include <cmath>

namespace gendp::sim {

RigidSpec rigid_spec(const PhysicsDescription& physics, bool is_static) {
  RigidSpec spec;
  for (const auto& piece : physics.pieces) {
    ShapePiece p;
    p.kind = ShapePiece::Kind::kConvexHull;
    p.points = piece.points;
    spec.pieces.push_back(std::move(p));
  }
  spec.mass = is_static ? 0.0 : physics.mass_kg;
  spec.friction = physics.friction;
  spec.centre_of_mass = physics.centre_of_mass;
  return spec;
}

Eigen::Isometry3d to_isometry(const BodyPose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const auto& q = p.orientation_xyzw;
  t.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position[0], p.position[1], p.position[2]);
  return t;
}

BodyPose to_body_pose(const Eigen::Isometry3d& t) {
  BodyPose p;
  const Eigen::Quaterniond q(t.linear());
  p.position = {t.translation().x(), t.translation().y(), t.translation().z()};
  p.orientation_xyzw = {q.x(), q.y(), q.z(), q.w()};
  return p;
}

namespace {

BodyPose yaw_pose(double x, double y, double z, double yaw) {
  BodyPose p;
  p.position = {x, y, z};
  p.orientation_xyzw = {0.0, 0.0, std::sin(yaw / 2), std::cos(yaw / 2)};
  return p;
}

}  // namespace

HangMugTask::HangMugTask(const TaskConfig& config) : Task(config) {}

std::vector<std::string> HangMugTask::instances(const std::string& split) const {
  return catalog_.ids(Category::kMug, split == "test" ? Split::kTest : Split::kTrain);
}

void HangMugTask::build_objects(const TaskRandomization& r) {
  mug_ = catalog_.make(r.instance);
  tree_ = catalog_.make(config().fixture == "test" ? "mug_tree_test_00" : "mug_tree_train_00");
  tree_id_ = scene().add_object("mug_tree", rigid_spec(tree_.physics, true),
                                yaw_pose(kTreeX, kTreeY, tree_.physics.rest_height, kTreeYaw));
  // Rolling friction (as the pencil's): without it a mug swinging on the branch kept swinging
  // for seconds (the handle rolls on the branch without loss) and could walk off it (twin
  // revision 5).
  RigidSpec mug_spec = rigid_spec(mug_.physics, false);
  mug_spec.rolling_friction = 0.01;
  mug_id_ = scene().add_object(
      "mug", mug_spec,
      yaw_pose(r.object_xy[0], r.object_xy[1], mug_.physics.rest_height, r.object_yaw));
}

Eigen::Isometry3d HangMugTask::mug_pose() const {
  return to_isometry(scene().pose(mug_id_));
}
Eigen::Isometry3d HangMugTask::tree_pose() const {
  return to_isometry(scene().pose(tree_id_));
}

bool HangMugTask::success() const {
  return hang_mug_success(mug_pose().translation(), holder_position());
}

}  // namespace gendp::sim
