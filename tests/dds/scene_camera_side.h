#pragma once
// The camera side of a DDS test or benchmark: a synthetic FieldScene's views published as a
// driver would (camera info and pose once, then colour (uniform grey) and the scene's depth
// image per instant, plus joint states), on the topics and QoS the policy node reads.
#include <memory>
#include <string>
#include <vector>

#include "platform/dds/camera_messages.h"
#include "platform/dds/dds_participant.h"
#include "platform/dds/dds_topic.h"
#include "platform/dds/dds_types.h"
#include "tests/support/field_scene.h"

namespace gendp::dds::test {

class SceneCameraSide {
 public:
  SceneCameraSide(const DdsParticipant& p, const std::vector<std::string>& views,
                  const ::gendp::test::FieldScene& scene)
      : height_(scene.height), width_(scene.width), joints_(p, kJointStatesTopic, state_qos()) {
    infos_.resize(views.size());
    color_.assign(static_cast<std::size_t>(scene.width * scene.height * 3), 90);
    for (std::size_t v = 0; v < views.size(); ++v) {
      color_w_.push_back(std::make_unique<DdsWriter<ImageMsg>>(
          p, image_topic(views[v], ImageStream::kColor), image_qos()));
      depth_w_.push_back(std::make_unique<DdsWriter<ImageMsg>>(
          p, image_topic(views[v], ImageStream::kDepth), image_qos()));
      info_w_.push_back(std::make_unique<DdsWriter<CameraInfoMsg>>(p, camera_info_topic(views[v]),
                                                                   camera_info_qos()));
      pose_w_.push_back(std::make_unique<DdsWriter<PoseStampedMsg>>(p, camera_pose_topic(views[v]),
                                                                    camera_info_qos()));
      infos_[v].set(scene.intrinsic(), scene.height, scene.width, 0.0);
      info_w_[v]->write(infos_[v].msg());
      pose_w_[v]->write(
          camera_pose_message(scene.world_in_camera(static_cast<int>(v)), 0.0, world_));
      depth_.push_back(scene.depth(static_cast<int>(v)));
    }
  }

  // The policy node's readers matched the joint and image writers.
  bool wait_for_node(double timeout_s) const {
    return joints_.wait_for_readers(1, timeout_s) &&
           color_w_.back()->wait_for_readers(1, timeout_s);
  }

  void write_color(std::size_t v, double stamp) {
    ImageMsg m = header(stamp);
    m.encoding = rgb8_;
    m.step = m.width * 3;
    m.data._length = m.data._maximum = static_cast<std::uint32_t>(color_.size());
    m.data._buffer = color_.data();
    color_w_[v]->write(m);
  }

  void write_depth(std::size_t v, double stamp) {
    ImageMsg m = header(stamp);
    m.encoding = mono16_;
    m.step = m.width * 2;
    m.data._length = m.data._maximum = static_cast<std::uint32_t>(depth_[v].size() * 2);
    m.data._buffer = reinterpret_cast<std::uint8_t*>(depth_[v].data());
    depth_w_[v]->write(m);
  }

  void write_joints(double stamp, std::vector<double>& q) {
    JointStateMsg js{};
    js.header.stamp = to_time_msg(stamp);
    js.position._length = js.position._maximum = static_cast<std::uint32_t>(q.size());
    js.position._buffer = q.data();
    joints_.write(js);
  }

  std::size_t views() const { return color_w_.size(); }

 private:
  ImageMsg header(double stamp) {
    ImageMsg m{};
    m.header.stamp = to_time_msg(stamp);
    m.header.frame_id = world_;
    m.height = static_cast<std::uint32_t>(height_);
    m.width = static_cast<std::uint32_t>(width_);
    return m;
  }

  int height_, width_;
  char world_[6] = "world", rgb8_[5] = "rgb8", mono16_[6] = "16UC1";
  std::vector<std::uint8_t> color_;
  std::vector<std::vector<std::uint16_t>> depth_;
  std::vector<CameraInfoMessage> infos_;
  std::vector<std::unique_ptr<DdsWriter<ImageMsg>>> color_w_, depth_w_;
  std::vector<std::unique_ptr<DdsWriter<CameraInfoMsg>>> info_w_;
  std::vector<std::unique_ptr<DdsWriter<PoseStampedMsg>>> pose_w_;
  DdsWriter<JointStateMsg> joints_;
};

}  // namespace gendp::dds::test
