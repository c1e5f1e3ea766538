#include "sim_bullet/camera_rig.h"

#include <cmath>

#include "core/init_error.h"

namespace gendp::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 sub(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec3& a) {
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}
Vec3 scaled(const Vec3& a, double s) {
  return {a[0] * s, a[1] * s, a[2] * s};
}

void require(bool ok, const char* field, const char* rule) {
  if (!ok) throw InitError(std::string("camera rig: ") + field + " " + rule);
}

}  // namespace

std::array<double, 9> CameraModel::intrinsic_matrix() const {
  return {intrinsics.fx, 0.0, intrinsics.cx, 0.0, intrinsics.fy, intrinsics.cy, 0.0, 0.0, 1.0};
}

std::array<double, 3> CameraModel::project(const Vec3& world) const {
  const Vec3 c = world_in_camera.apply(world);
  return {intrinsics.fx * c[0] / c[2] + intrinsics.cx, intrinsics.fy * c[1] / c[2] + intrinsics.cy,
          c[2]};
}

RigidTransform look_at(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vec3 fwd = sub(target, eye);
  const double fn = norm(fwd);
  if (!(fn > 1e-9)) throw InitError("look_at: eye and target coincide");
  const Vec3 z = scaled(fwd, 1.0 / fn);
  const Vec3 xr = cross(z, up);  // image x (right) = forward x up  for y = down
  const double xn = norm(xr);
  if (!(xn > 1e-9)) throw InitError("look_at: up is parallel to the viewing direction");
  const Vec3 x = scaled(xr, 1.0 / xn);
  const Vec3 y = cross(z, x);  // down
  // Rows of R_cam<-world are the camera axes in world coordinates.
  RigidTransform t;
  t.r = {x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]};
  const Vec3 re = t.rotate(eye);
  t.t = {-re[0], -re[1], -re[2]};
  return t;
}

void CameraRigConfig::validate() const {
  require(full_height > 0 && full_width > 0, "full_height/full_width", "must be > 0");
  require(std::isfinite(full_fx) && full_fx > 0, "full_fx", "must be finite and > 0");
  require(std::isfinite(full_fy) && full_fy > 0, "full_fy", "must be finite and > 0");
  require(std::isfinite(full_cx) && std::isfinite(full_cy), "full_cx/full_cy", "must be finite");
  require(std::isfinite(resize_ratio) && resize_ratio > 0 && resize_ratio <= 1, "resize_ratio",
          "must be in (0, 1]");
  require(std::lround(full_height * resize_ratio) > 0 && std::lround(full_width * resize_ratio) > 0,
          "resize_ratio", "gives an empty image");
  require(std::isfinite(radius) && radius > 0, "radius", "must be finite and > 0");
  require(std::isfinite(bottom_azimuth_deg), "bottom_azimuth_deg", "must be finite");
  require(std::isfinite(top_azimuth_deg), "top_azimuth_deg", "must be finite");
  require(std::isfinite(bottom_height) && std::isfinite(top_height), "bottom_height/top_height",
          "must be finite");
  for (double c : target) require(std::isfinite(c), "target", "must be finite");
  for (double c : top_target) require(std::isfinite(c), "top_target", "must be finite");
}

std::vector<CameraModel> make_camera_rig(const CameraRigConfig& cfg) {
  cfg.validate();
  std::vector<CameraModel> cams;
  const double heights[2] = {cfg.bottom_height, cfg.top_height};
  for (int level = 0; level < 2; ++level)
    for (int side = 0; side < 2; ++side) {
      const double left = (level == 0 ? cfg.bottom_azimuth_deg : cfg.top_azimuth_deg) * kPi / 180.0;
      const double az = side == 0 ? left : -left;
      CameraModel cam;
      cam.name = kSpecViewNames[level * 2 + side];
      cam.height = static_cast<int>(std::lround(cfg.full_height * cfg.resize_ratio));
      cam.width = static_cast<int>(std::lround(cfg.full_width * cfg.resize_ratio));
      cam.intrinsics.fx = static_cast<float>(cfg.full_fx * cfg.resize_ratio);
      cam.intrinsics.fy = static_cast<float>(cfg.full_fy * cfg.resize_ratio);
      cam.intrinsics.cx = static_cast<float>(cfg.full_cx * cfg.resize_ratio);
      cam.intrinsics.cy = static_cast<float>(cfg.full_cy * cfg.resize_ratio);
      const Vec3& aim = level == 0 ? cfg.target : cfg.top_target;
      const Vec3 eye = {aim[0] + cfg.radius * std::cos(az), aim[1] + cfg.radius * std::sin(az),
                        heights[level]};
      cam.world_in_camera = look_at(eye, aim);
      cams.push_back(cam);
    }
  return cams;
}

CameraRigConfig camera_rig_preset(const std::string& name) {
  CameraRigConfig cfg;
  if (name == "front") return cfg;
  if (name == "around") {
    cfg.name = name;
    cfg.top_azimuth_deg = 125.0;
    cfg.top_target = {0.0, -0.05, 0.08};
    return cfg;
  }
  throw InitError("camera rig '" + name + "': unknown (front or around)");
}

}  // namespace gendp::sim
