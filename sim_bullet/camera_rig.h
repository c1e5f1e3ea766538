#pragma once
// The twin's pinhole cameras and the spec's 4-view rig (spec §1).
//
// Camera model (the same one kernels/geometry.h and the semantic field use):
//   camera frame = OpenCV: x right, y down, z forward (optical axis);
//   u = fx * x / z + cx (column), v = fy * y / z + cy (row), pixel centres at integers;
//   extrinsic = world-in-camera T_cam<-world (p_cam = R p_world + t), stored row-major 4 x 4
//   exactly as episodes record `<view>_extrinsic`; `<view>_intrinsic` is the 3 x 3
//   [[fx, 0, cx], [0, fy, cy], [0, 0, 1]].
//
// The default rig renders 240 x 320 views with the intrinsics of a 480 x 640 camera scaled by
// resize_ratio 0.5 (spec §1.1): K_small = 0.5 * K_full except K[2][2] = 1. With pixel centres
// at integers a nearest-neighbour 2x downsample keeps full-res pixel 2u, whose centre maps to
// cx_full / 2 + u: scaling K by 0.5 is then exact, so rendering at 240 x 320 with K_small is
// the same image as rendering 480 x 640 and resizing.
#include <array>
#include <string>
#include <vector>

#include "kernels/geometry.h"
#include "sim_bullet/triangle_mesh.h"

namespace gendp::sim {

struct CameraModel {
  std::string name;
  int height = 240, width = 320;
  kernels::Intrinsics intrinsics;
  RigidTransform world_in_camera;  // T_cam<-world

  RigidTransform camera_in_world() const { return world_in_camera.inverse(); }
  // Row-major 3 x 3 and 4 x 4, the episode file layout.
  std::array<double, 9> intrinsic_matrix() const;
  std::array<double, 16> extrinsic_matrix() const { return world_in_camera.matrix4(); }
  // Projects a world point: (u, v, z_cam). z <= 0 means behind the camera.
  std::array<double, 3> project(const Vec3& world) const;
};

// world_in_camera of a camera at `eye` looking at `target` with world `up` roughly up in the
// image (image y = down). Throws InitError if eye == target or up is parallel to the view.
RigidTransform look_at(const Vec3& eye, const Vec3& target, const Vec3& up = {0, 0, 1});

// The spec's view names, in the order the rig returns them.
inline const std::array<const char*, 4> kSpecViewNames = {"left_bottom_view", "right_bottom_view",
                                                          "left_top_view", "right_top_view"};

// Rig geometry: cameras on a circle around the workspace centre. "left" is the +y side of
// the workspace seen from +x (the side opposite the robot base, which sits at -x), "right"
// the -y side; "bottom" low and "top" high. The bottom pair looks at `target`, the top pair at
// `top_target`, each from `radius` away.
struct CameraRigConfig {
  // The named rig it came from (camera_rig_preset); demonstrations and eval.json record it.
  std::string name = "front";
  // Full-resolution camera (spec §1.1: recorded at 480 x 640, resized by resize_ratio).
  int full_height = 480, full_width = 640;
  double full_fx = 606.0, full_fy = 606.0;  // ~RealSense D415 colour at 640 x 480
  double full_cx = 320.0, full_cy = 240.0;
  double resize_ratio = 0.5;  // rendered size = round(full * ratio); K scaled by it

  Vec3 target = {0.0, 0.1, 0.08};      // workspace centre the views aim at (m, world)
  Vec3 top_target = {0.0, 0.1, 0.08};  // the top pair's (the same in the default rig)
  double radius = 0.70;                // horizontal distance of every camera from target
  // Azimuth of the left views, from +x towards +y; right views use its negative. Bottom and
  // top views apart, so one pair can look from the robot's side (> 90 degrees).
  double bottom_azimuth_deg = 55.0;
  double top_azimuth_deg = 55.0;
  double bottom_height = 0.25;  // camera z (m)
  double top_height = 0.65;

  // Throws InitError naming the field (sizes > 0, focal lengths > 0, finite, ratio in
  // (0, 1], radius > 0, heights finite).
  void validate() const;
};

// The 4 spec views in kSpecViewNames order.
std::vector<CameraModel> make_camera_rig(const CameraRigConfig& config = {});

// The twin's named rigs (`gendp collect / eval --camera-rig`):
//   "front"  (the default): all four cameras on the +x side, at +-55 degrees. A mug on the -y
//            side whose handle points away from the near pair shows no handle (the tree hides
//            it from the far pair).
//   "around": the bottom pair as "front", the top pair at +-125 degrees, beside the robot
//            base, aimed 15 cm further to -y (between the mugs' area and the tree, so the
//            near top view frames the mugs): every side of a mug faces a camera.
// Throws InitError naming the rig for any other name.
CameraRigConfig camera_rig_preset(const std::string& name);

}  // namespace gendp::sim
