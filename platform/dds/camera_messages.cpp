#include "platform/dds/camera_messages.h"

#include <Eigen/Geometry>

namespace gendp::dds {

void CameraInfoMessage::set(const Matrix3Rows& k, int height, int width, double stamp) {
  msg_.header.stamp = to_time_msg(stamp);
  msg_.header.frame_id = frame_;
  msg_.height = static_cast<std::uint32_t>(height);
  msg_.width = static_cast<std::uint32_t>(width);
  msg_.distortion_model = model_;
  msg_.d._maximum = msg_.d._length = static_cast<std::uint32_t>(d_.size());
  msg_.d._buffer = d_.data();
  msg_.d._release = false;
  for (int i = 0; i < 9; ++i) {
    msg_.k[i] = k[i];
    msg_.r[i] = (i % 4 == 0) ? 1.0 : 0.0;
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) msg_.p[4 * r + c] = c < 3 ? k[3 * r + c] : 0.0;
  }
  msg_.binning_x = msg_.binning_y = 0;
}

PoseStampedMsg camera_pose_message(const Matrix4Rows& w2c, double stamp, char* frame_id_world) {
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = w2c[i];
  Eigen::Isometry3d t(m);
  const Eigen::Isometry3d c2w = t.inverse();
  const Eigen::Quaterniond q(c2w.linear());
  PoseStampedMsg p{};
  p.header.stamp = to_time_msg(stamp);
  p.header.frame_id = frame_id_world;
  p.pose.position = {c2w.translation().x(), c2w.translation().y(), c2w.translation().z()};
  p.pose.orientation = {q.x(), q.y(), q.z(), q.w()};
  return p;
}

Matrix3Rows intrinsic_from(const CameraInfoMsg& m) {
  Matrix3Rows k;
  for (int i = 0; i < 9; ++i) k[i] = m.k[i];
  return k;
}

Matrix4Rows world_in_camera_from(const PoseStampedMsg& m) {
  const auto& o = m.pose.orientation;
  Eigen::Isometry3d c2w = Eigen::Isometry3d::Identity();
  c2w.linear() = Eigen::Quaterniond(o.w, o.x, o.y, o.z).normalized().toRotationMatrix();
  c2w.translation() = Eigen::Vector3d(m.pose.position.x, m.pose.position.y, m.pose.position.z);
  const Eigen::Matrix4d w2c = c2w.inverse().matrix();
  Matrix4Rows out;
  for (int i = 0; i < 16; ++i) out[i] = w2c(i / 4, i % 4);
  out[12] = out[13] = out[14] = 0.0;
  out[15] = 1.0;
  return out;
}

}  // namespace gendp::dds
