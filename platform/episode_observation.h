#pragma once
// A recorded episode (spec §6 layout) as the observation pipeline's input, frame by frame:
// the robot set at the recorded base poses (frame 0), each field view's camera from that
// frame's matrices, the colour / depth (/ simulated label) images, and the model's joint
// positions sliced from observations/full_joint_pos. Used by training's field precompute
// and by `gendp viz field-episode`, so both read episodes one way.
//
// full_joint_pos holds one block per arm; a block may list mimic-driven joints after the
// model's positions (Franka records both fingers, the model drives the second by mimic), so
// the first positions of each block are the model's.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/camera_model.h"
#include "core/observation_pipeline.h"
#include "core/robot_model.h"
#include "core/semantic_field_config.h"
#include "platform/episode_file.h"

namespace gendp {

class EpisodeObservation {
 public:
  // episode must outlive this object. InitError naming `source` and the key: a view the
  // field needs is missing, the image size differs from the field config, or the joint
  // columns do not fit the robot description.
  EpisodeObservation(const Episode& episode, const SemanticFieldConfig& field,
                     std::shared_ptr<const RobotModel> model, const std::string& source);

  const RobotSet& robots() const { return robots_; }
  // Points views() and joint_positions() at frame t. InitError naming the frame and view
  // on invalid camera matrices.
  void load_frame(std::int64_t t);
  std::span<const ObservationView> views() const { return views_; }
  std::span<const double> joint_positions() const { return q_; }
  // The field views' cameras of the last loaded frame.
  const std::vector<CameraModel>& cameras() const { return cameras_; }

 private:
  const Episode& ep_;
  std::string source_;
  RobotSet robots_;
  std::vector<const EpisodeView*> recorded_;
  std::vector<CameraModel> cameras_;
  std::vector<ObservationView> views_;
  std::vector<double> q_;
  int per_arm_ = 0, block_ = 0;
};

}  // namespace gendp
