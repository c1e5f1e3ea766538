#include "platform/episode_observation.h"

#include <algorithm>

#include "core/init_error.h"

namespace gendp {
namespace {

std::vector<ArmPlacement> placements(const Episode& e, std::shared_ptr<const RobotModel> model,
                                     const std::string& source) {
  if (e.frames < 1 || e.robot_base_pose_in_world.size() < static_cast<std::size_t>(16 * e.arms)) {
    throw InitError("episode '" + source +
                    "': observations/robot_base_pose_in_world has no pose for every arm");
  }
  std::vector<ArmPlacement> arms;
  for (int a = 0; a < e.arms; ++a) {
    Eigen::Isometry3d b = Eigen::Isometry3d::Identity();
    const double* m = &e.robot_base_pose_in_world[static_cast<std::size_t>(a) * 16];  // frame 0
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) b.matrix()(r, c) = m[r * 4 + c];
    arms.push_back({"arm" + std::to_string(a), model, b});
  }
  return arms;
}

}  // namespace

EpisodeObservation::EpisodeObservation(const Episode& episode, const SemanticFieldConfig& field,
                                       std::shared_ptr<const RobotModel> model,
                                       const std::string& source)
    : ep_(episode), source_(source), robots_(placements(episode, std::move(model), source)) {
  per_arm_ = robots_.num_positions() / ep_.arms;
  block_ = ep_.full_joint_pos_dim / ep_.arms;
  if (ep_.full_joint_pos_dim % ep_.arms != 0 || block_ < per_arm_) {
    throw InitError("episode '" + source_ + "': observations/full_joint_pos has " +
                    std::to_string(ep_.full_joint_pos_dim) + " columns for " +
                    std::to_string(ep_.arms) + " arm(s); the robot description needs " +
                    std::to_string(per_arm_) + " positions per arm");
  }
  if (ep_.height != field.image_height || ep_.width != field.image_width) {
    throw InitError("episode '" + source_ + "': images are " + std::to_string(ep_.height) + "x" +
                    std::to_string(ep_.width) + ", the field config expects " +
                    std::to_string(field.image_height) + "x" + std::to_string(field.image_width));
  }
  for (const std::string& name : field.views) {
    const EpisodeView* v = ep_.view(name);
    if (!v) {
      throw InitError("episode '" + source_ + "': observations/images/" + name +
                      "_color missing (view required by the field config)");
    }
    recorded_.push_back(v);
  }
  cameras_.resize(recorded_.size());
  views_.resize(recorded_.size());
  q_.resize(static_cast<std::size_t>(robots_.num_positions()));
}

void EpisodeObservation::load_frame(std::int64_t t) {
  if (t < 0 || t >= ep_.frames) {
    throw InitError("episode '" + source_ + "': frame " + std::to_string(t) + " of " +
                    std::to_string(ep_.frames));
  }
  const std::size_t pix =
      static_cast<std::size_t>(ep_.height) * static_cast<std::size_t>(ep_.width);
  const auto ft = static_cast<std::size_t>(t);
  for (std::size_t v = 0; v < recorded_.size(); ++v) {
    const EpisodeView& ev = *recorded_[v];
    Matrix3Rows k;
    Matrix4Rows x;
    std::copy_n(&ev.intrinsic[ft * 9], 9, k.begin());
    std::copy_n(&ev.extrinsic[ft * 16], 16, x.begin());
    try {
      cameras_[v] = CameraModel::make(ev.name, k, x, ep_.width, ep_.height);
    } catch (const InitError& e) {
      throw InitError("episode '" + source_ + "': frame " + std::to_string(t) +
                      ": observations/images/" + ev.name + "_intrinsic/_extrinsic: " + e.what());
    }
    ObservationView& o = views_[v];
    o.camera = &cameras_[v];
    o.color = {&ev.color[ft * pix * 3], ep_.height, ep_.width};
    o.depth = {&ev.depth[ft * pix], ep_.height, ep_.width};
    o.part_labels = ev.part_labels.empty()
                        ? LabelImageView{}
                        : LabelImageView{&ev.part_labels[ft * pix], ep_.height, ep_.width};
    o.instance_labels = ev.instance_labels.empty()
                            ? LabelImageView{}
                            : LabelImageView{&ev.instance_labels[ft * pix], ep_.height, ep_.width};
  }
  for (int a = 0; a < ep_.arms; ++a) {
    const double* src = &ep_.full_joint_pos[ft * static_cast<std::size_t>(ep_.full_joint_pos_dim) +
                                            static_cast<std::size_t>(a * block_)];
    std::copy_n(src, per_arm_, &q_[static_cast<std::size_t>(a) * per_arm_]);
  }
}

}  // namespace gendp
