#pragma once
// Camera calibration over DDS: sensor_msgs/CameraInfo for the intrinsics (K row-major,
// R = I, P = [K | 0], distortion "plumb_bob" with zero coefficients: the images are
// rectified) and geometry_msgs/PoseStamped for the optical frame's pose in the world
// (OpenCV axes: x right, y down, z forward; frame_id "world"). Conversions to and from the
// episode layout's matrices (3x3 intrinsic, 4x4 world-in-camera, row-major).
#include <array>
#include <string>

#include "core/camera_model.h"
#include "platform/dds/dds_types.h"

namespace gendp::dds {

// Owns the storage a CameraInfo message points into.
class CameraInfoMessage {
 public:
  void set(const Matrix3Rows& k, int height, int width, double stamp);
  const CameraInfoMsg& msg() const { return msg_; }

 private:
  CameraInfoMsg msg_{};
  std::array<double, 5> d_{};
  char frame_[16] = "camera_optical";
  char model_[10] = "plumb_bob";
};

PoseStampedMsg camera_pose_message(const Matrix4Rows& world_in_camera, double stamp,
                                   char* frame_id_world);
Matrix3Rows intrinsic_from(const CameraInfoMsg& m);
Matrix4Rows world_in_camera_from(const PoseStampedMsg& m);

}  // namespace gendp::dds
