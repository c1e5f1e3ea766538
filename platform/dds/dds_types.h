#pragma once
// The message types gendp exchanges over DDS (platform/dds/idl, compiled by idlc), their
// TopicType registrations, and the topic names (ROS 2's "rt/" prefix, so ROS 2 nodes on
// Cyclone DDS see the same topics: rt/<view>/color/image_raw is ROS 2's /<view>/color/image_raw).
//
//   per camera view v (the field config's view names, e.g. left_top_view):
//     rt/<v>/color/image_raw             sensor_msgs/Image     rgb8         image_qos
//     rt/<v>/depth/image_raw             sensor_msgs/Image     16UC1 (mm)   image_qos
//     rt/<v>/color/camera_info           sensor_msgs/CameraInfo             camera_info_qos
//     rt/<v>/pose                        geometry_msgs/PoseStamped  camera pose in world
//                                                                   (frame_id "world")
//                                                                   camera_info_qos
//     rt/<v>/part_label/image_raw        sensor_msgs/Image 16UC1   the twin only (simulated
//     backbone) rt/<v>/instance_label/image_raw    sensor_msgs/Image 16UC1   the twin only
//   rt/joint_states                      sensor_msgs/JointState   state_qos
//   rt/ee_pose                           geometry_msgs/PoseStamped (TCP; arm 0)  state_qos
//   rt/robot_base_pose                   geometry_msgs/PoseStamped (arm 0's base in world)
//                                                                   camera_info_qos
//   rt/gendp/action_chunk                gendp_msgs/ActionChunk   action_qos
// Type names are ROS 2's DDS names, e.g. "sensor_msgs::msg::dds_::Image_".
#include <string>

#include "builtin_interfaces/msg/Time.h"
#include "gendp_msgs/msg/ActionChunk.h"
#include "geometry_msgs/msg/PoseStamped.h"
#include "platform/dds/dds_topic.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/JointState.h"

namespace gendp::dds {

using ImageMsg = sensor_msgs_msg_dds__Image_;
using CameraInfoMsg = sensor_msgs_msg_dds__CameraInfo_;
using JointStateMsg = sensor_msgs_msg_dds__JointState_;
using PoseStampedMsg = geometry_msgs_msg_dds__PoseStamped_;
using ActionChunkMsg = gendp_msgs_msg_dds__ActionChunk_;
using ArmStepMsg = gendp_msgs_msg_dds__ArmStep_;
using TimeMsg = builtin_interfaces_msg_dds__Time_;

template <>
struct TopicType<ImageMsg> {
  static const dds_topic_descriptor_t* descriptor() { return &sensor_msgs_msg_dds__Image__desc; }
};
template <>
struct TopicType<CameraInfoMsg> {
  static const dds_topic_descriptor_t* descriptor() {
    return &sensor_msgs_msg_dds__CameraInfo__desc;
  }
};
template <>
struct TopicType<JointStateMsg> {
  static const dds_topic_descriptor_t* descriptor() {
    return &sensor_msgs_msg_dds__JointState__desc;
  }
};
template <>
struct TopicType<PoseStampedMsg> {
  static const dds_topic_descriptor_t* descriptor() {
    return &geometry_msgs_msg_dds__PoseStamped__desc;
  }
};
template <>
struct TopicType<ActionChunkMsg> {
  static const dds_topic_descriptor_t* descriptor() {
    return &gendp_msgs_msg_dds__ActionChunk__desc;
  }
};

enum class ImageStream { kColor, kDepth, kPartLabel, kInstanceLabel };

std::string image_topic(const std::string& view, ImageStream stream);
std::string camera_info_topic(const std::string& view);
std::string camera_pose_topic(const std::string& view);
inline constexpr const char* kJointStatesTopic = "rt/joint_states";
inline constexpr const char* kEePoseTopic = "rt/ee_pose";
inline constexpr const char* kRobotBasePoseTopic = "rt/robot_base_pose";
inline constexpr const char* kActionChunkTopic = "rt/gendp/action_chunk";

// ROS 2 time <-> seconds (sec may be negative; nanosec < 1e9).
TimeMsg to_time_msg(double seconds);
double to_seconds(const TimeMsg& t);

}  // namespace gendp::dds
