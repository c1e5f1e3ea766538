#include "sim_bullet/twin_cameras.h"

#include "core/mesh_file.h"
#include "core/robot_model.h"
#include "sim_bullet/object_catalog.h"
#include "sim_bullet/render_jitter.h"
#include "sim_bullet/world.h"

namespace gendp::sim {
namespace {

RigidTransform to_rigid(const BodyPose& p) {
  return RigidTransform::from_quaternion(p.orientation_xyzw, p.position);
}

RigidTransform to_rigid(const Eigen::Isometry3d& t) {
  RigidTransform r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.r[3 * i + j] = t.linear()(i, j);
    r.t[i] = t.translation()[i];
  }
  return r;
}

}  // namespace

TwinCameras::TwinCameras(const std::string& robot_urdf, const CameraRigConfig& rig,
                         const RasterizerConfig& raster)
    : recorder_((rig.validate(), make_camera_rig(rig)), raster) {
  // Robot visual meshes (URDF <visual> meshes through core/mesh_file), grey, part "robot".
  const RobotModel model = RobotModel::from_urdf_file(robot_urdf);
  Material grey;
  grey.base = {210, 210, 215};
  for (int l = 0; l < model.num_links(); ++l) {
    for (const LinkVisual& v : model.link_visuals(l)) {
      if (v.kind != LinkVisual::Kind::kMesh) continue;
      const gendp::TriangleMesh m = load_mesh_file(v.mesh_path, v.scale);
      TriangleMesh mesh;
      mesh.materials = {grey};
      for (const auto& p : m.vertices) mesh.positions.push_back(p);
      for (const auto& t : m.triangles) {
        mesh.triangles.push_back({static_cast<std::uint32_t>(t[0]),
                                  static_cast<std::uint32_t>(t[1]),
                                  static_cast<std::uint32_t>(t[2])});
        mesh.part.push_back(kPartRobot);
        mesh.material.push_back(0);
      }
      TriangleMesh placed;
      placed.materials = {grey};
      placed.append(mesh, to_rigid(v.origin));
      robot_links_.push_back(model.link_name(l));
      robot_meshes_.push_back({static_cast<int>(robot_links_.size()) - 1, std::move(placed)});
    }
  }
  Material wood;
  wood.base = {170, 150, 120};
  const auto& h = WorldConfig{}.table_half_extents;
  table_ = make_box({h[0], h[1], h[2]}, kPartTable, wood);
}

void TwinCameras::begin_episode(const Task& task, std::uint64_t seed) {
  const auto objects = task.objects();
  object_meshes_.clear();
  object_meshes_.reserve(objects.size());  // scene_ points into it
  for (std::size_t i = 0; i < objects.size(); ++i) {
    object_meshes_.push_back(objects[i].first->mesh);
    jitter_colours(object_meshes_.back(), 0.1f, seed * 16 + i);
  }
  scene_ = Scene{};
  RigidTransform table_pose;
  table_pose.t = {0.0, 0.0, -WorldConfig{}.table_half_extents[2]};
  scene_.objects.push_back({&table_, table_pose, 0, true});
  robot_first_ = scene_.objects.size();
  for (const auto& rm : robot_meshes_) scene_.objects.push_back({&rm.second, {}, 0, true});
  objects_first_ = scene_.objects.size();
  const ObjectCatalog catalog;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const std::string& id = objects[i].first->id;
    const std::uint16_t label =
        catalog.contains(id) ? catalog.instance_label(id) : static_cast<std::uint16_t>(900 + i);
    scene_.objects.push_back({&object_meshes_[i], {}, label, true});
  }
  lighting_ = jitter_lighting(Lighting{}, LightingJitter{}, seed);
  recorder_.restart();
}

void TwinCameras::pose(const Task& task) {
  const RobotBody& robot = task.robot();
  for (std::size_t k = 0; k < robot_meshes_.size(); ++k) {
    scene_.objects[robot_first_ + k].pose =
        to_rigid(robot.link_pose(robot_links_[robot_meshes_[k].first]));
  }
  const auto objects = task.objects();
  for (std::size_t i = 0; i < objects.size(); ++i) {
    scene_.objects[objects_first_ + i].pose = to_rigid(task.scene().pose(objects[i].second));
  }
}

void TwinCameras::render(const Task& task) {
  pose(task);
  recorder_.render(scene_, lighting_);
}

void TwinCameras::record(const Task& task, Episode& episode) {
  pose(task);
  recorder_.record(scene_, lighting_, episode);
}

}  // namespace gendp::sim
