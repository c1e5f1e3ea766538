#include "platform/dds/episode_recorder.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/init_error.h"
#include "core/rotation_repr.h"
#include "platform/dds/camera_messages.h"

namespace gendp::dds {
namespace {

std::int64_t stamp_ns(const TimeMsg& t) {
  return static_cast<std::int64_t>(t.sec) * 1000000000 + static_cast<std::int64_t>(t.nanosec);
}

// Deeper than the publishers' keep-last 1, so a sample is not overwritten between polls.
StreamQos recorder_qos(StreamQos q) {
  q.depth = std::max(q.depth, 4);
  return q;
}

Eigen::Isometry3d isometry(const PoseStampedMsg& m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const auto& o = m.pose.orientation;
  t.linear() = Eigen::Quaterniond(o.w, o.x, o.y, o.z).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(m.pose.position.x, m.pose.position.y, m.pose.position.z);
  return t;
}

void push_pose7(std::vector<double>& out, const Eigen::Isometry3d& t, double gripper) {
  const Eigen::Vector3d e = matrix_to_euler_xyz(t.linear());
  out.insert(out.end(), {t.translation().x(), t.translation().y(), t.translation().z(), e.x(),
                         e.y(), e.z(), gripper});
}

}  // namespace

struct EpisodeRecorder::Frame {
  struct ViewImages {
    std::vector<std::uint8_t> color;
    std::vector<std::uint16_t> depth, part, instance;
    bool has_color = false, has_depth = false, has_part = false, has_instance = false;
  };
  std::int64_t stamp = 0;
  std::vector<ViewImages> views;
  std::vector<double> q, qd;
  bool has_joints = false, has_ee = false;
  Eigen::Isometry3d ee = Eigen::Isometry3d::Identity();
  // Filled when the frame completes.
  std::vector<Matrix3Rows> k;
  std::vector<Matrix4Rows> w2c;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
};

struct EpisodeRecorder::Impl {
  struct ViewReaders {
    std::unique_ptr<DdsReader<ImageMsg>> color, depth, part, instance;
    std::unique_ptr<DdsReader<CameraInfoMsg>> info;
    std::unique_ptr<DdsReader<PoseStampedMsg>> pose;
    std::optional<Matrix3Rows> k;
    std::optional<Matrix4Rows> w2c;
  };
  std::vector<ViewReaders> views;
  std::unique_ptr<DdsReader<JointStateMsg>> joints;
  std::unique_ptr<DdsReader<PoseStampedMsg>> ee, base;
  std::unique_ptr<DdsReader<ActionChunkMsg>> chunks;
  std::optional<Eigen::Isometry3d> base_pose;
};

std::string RecorderCounts::report() const {
  return "frames " + std::to_string(frames) + ", dropped incomplete " +
         std::to_string(dropped_incomplete) + ", chunks " + std::to_string(chunks) + ", episodes " +
         std::to_string(episodes) + "; messages " + messages.report();
}

EpisodeRecorder::EpisodeRecorder(const DdsParticipant& p, const EpisodeRecorderConfig& config)
    : config_(config), impl_(std::make_unique<Impl>()) {
  if (config_.views.empty()) throw InitError("record: no camera views configured");
  if (config_.height <= 0 || config_.width <= 0) throw InitError("record: image size must be > 0");
  if (config_.arm_joints <= 0 || config_.arm_joints > config_.joint_count) {
    throw InitError("record: arm joints (" + std::to_string(config_.arm_joints) +
                    ") must be in [1, joint count " + std::to_string(config_.joint_count) + "]");
  }
  const StreamQos iq = recorder_qos(image_qos());
  for (const std::string& v : config_.views) {
    Impl::ViewReaders r;
    r.color = std::make_unique<DdsReader<ImageMsg>>(p, image_topic(v, ImageStream::kColor), iq);
    r.depth = std::make_unique<DdsReader<ImageMsg>>(p, image_topic(v, ImageStream::kDepth), iq);
    if (config_.labels) {
      r.part =
          std::make_unique<DdsReader<ImageMsg>>(p, image_topic(v, ImageStream::kPartLabel), iq);
      r.instance =
          std::make_unique<DdsReader<ImageMsg>>(p, image_topic(v, ImageStream::kInstanceLabel), iq);
    }
    r.info = std::make_unique<DdsReader<CameraInfoMsg>>(p, camera_info_topic(v), camera_info_qos());
    r.pose =
        std::make_unique<DdsReader<PoseStampedMsg>>(p, camera_pose_topic(v), camera_info_qos());
    impl_->views.push_back(std::move(r));
  }
  impl_->joints =
      std::make_unique<DdsReader<JointStateMsg>>(p, kJointStatesTopic, recorder_qos(state_qos()));
  impl_->ee =
      std::make_unique<DdsReader<PoseStampedMsg>>(p, kEePoseTopic, recorder_qos(state_qos()));
  impl_->base =
      std::make_unique<DdsReader<PoseStampedMsg>>(p, kRobotBasePoseTopic, camera_info_qos());
  impl_->chunks = std::make_unique<DdsReader<ActionChunkMsg>>(p, kActionChunkTopic, action_qos());
}

EpisodeRecorder::~EpisodeRecorder() = default;

std::int64_t EpisodeRecorder::current_frames() const {
  return static_cast<std::int64_t>(current_.size());
}

bool EpisodeRecorder::wait(double timeout_s) {
  return impl_->views.front().color->wait(timeout_s);
}

int EpisodeRecorder::poll() {
  Impl& m = *impl_;
  const std::size_t nv = config_.views.size();
  const std::size_t pix = static_cast<std::size_t>(config_.height) * config_.width;
  auto frame_at = [&](std::int64_t s) -> Frame& {
    auto& f = pending_[s];
    if (!f) {
      f = std::make_unique<Frame>();
      f->stamp = s;
      f->views.resize(nv);
    }
    return *f;
  };
  int n = 0;
  // Calibration and base pose first: a frame completes only once they are known.
  for (std::size_t v = 0; v < nv; ++v) {
    Impl::ViewReaders& r = m.views[v];
    n += r.info->take([&](const CameraInfoMsg& msg, const dds_sample_info_t&) {
      const Verdict vd = validate_camera_info(msg, static_cast<std::uint32_t>(config_.height),
                                              static_cast<std::uint32_t>(config_.width));
      counts_.messages.add(vd);
      if (vd.ok) r.k = intrinsic_from(msg);
    });
    n += r.pose->take([&](const PoseStampedMsg& msg, const dds_sample_info_t&) {
      const Verdict vd = validate_pose(msg);
      counts_.messages.add(vd);
      if (vd.ok) r.w2c = world_in_camera_from(msg);
    });
  }
  n += m.base->take([&](const PoseStampedMsg& msg, const dds_sample_info_t&) {
    const Verdict vd = validate_pose(msg);
    counts_.messages.add(vd);
    if (vd.ok) m.base_pose = isometry(msg);
  });
  const auto h = static_cast<std::uint32_t>(config_.height),
             w = static_cast<std::uint32_t>(config_.width);
  for (std::size_t v = 0; v < nv; ++v) {
    Impl::ViewReaders& r = m.views[v];
    n += r.color->take([&](const ImageMsg& msg, const dds_sample_info_t&) {
      const Verdict vd = validate_image(msg, {h, w, "rgb8"});
      counts_.messages.add(vd);
      if (!vd.ok) return;
      Frame::ViewImages& im = frame_at(stamp_ns(msg.header.stamp)).views[v];
      im.color.assign(msg.data._buffer, msg.data._buffer + pix * 3);
      im.has_color = true;
    });
    auto take16 = [&](DdsReader<ImageMsg>* reader, int which) {
      if (!reader) return;
      n += reader->take([&](const ImageMsg& msg, const dds_sample_info_t&) {
        const Verdict vd = validate_image(msg, {h, w, "16UC1"});
        counts_.messages.add(vd);
        if (!vd.ok) return;
        Frame::ViewImages& im = frame_at(stamp_ns(msg.header.stamp)).views[v];
        std::vector<std::uint16_t>& dst = which == 0   ? im.depth
                                          : which == 1 ? im.part
                                                       : im.instance;
        dst.resize(pix);
        std::memcpy(dst.data(), msg.data._buffer, pix * sizeof(std::uint16_t));
        (which == 0 ? im.has_depth : which == 1 ? im.has_part : im.has_instance) = true;
      });
    };
    take16(r.depth.get(), 0);
    take16(r.part.get(), 1);
    take16(r.instance.get(), 2);
  }
  const auto dof = static_cast<std::uint32_t>(config_.joint_count);
  n += m.joints->take([&](const JointStateMsg& msg, const dds_sample_info_t&) {
    const Verdict vd = validate_joint_state(msg, dof);
    counts_.messages.add(vd);
    if (!vd.ok) return;
    Frame& f = frame_at(stamp_ns(msg.header.stamp));
    f.q.assign(msg.position._buffer, msg.position._buffer + dof);
    if (msg.velocity._length == dof) {
      f.qd.assign(msg.velocity._buffer, msg.velocity._buffer + dof);
    } else {
      f.qd.assign(dof, 0.0);
    }
    f.has_joints = true;
  });
  n += m.ee->take([&](const PoseStampedMsg& msg, const dds_sample_info_t&) {
    const Verdict vd = validate_pose(msg);
    counts_.messages.add(vd);
    if (!vd.ok) return;
    Frame& f = frame_at(stamp_ns(msg.header.stamp));
    f.ee = isometry(msg);
    f.has_ee = true;
  });
  ChunkLimits limits;
  n += m.chunks->take([&](const ActionChunkMsg& msg, const dds_sample_info_t&) {
    const Verdict vd = validate_action_chunk(msg, limits, last_sequence_);
    counts_.messages.add(vd);
    if (!vd.ok) return;
    last_sequence_ = msg.sequence_id;
    chunks_.push_back(decode_action_chunk(msg));
    ++counts_.chunks;
  });
  // Complete frames, in stamp order.
  const bool calibrated =
      m.base_pose && std::all_of(m.views.begin(), m.views.end(),
                                 [](const Impl::ViewReaders& r) { return r.k && r.w2c; });
  if (calibrated) {
    for (auto it = pending_.begin(); it != pending_.end();) {
      const Frame& f = *it->second;
      bool ok = f.has_joints && f.has_ee;
      for (const auto& im : f.views) {
        ok = ok && im.has_color && im.has_depth &&
             (!config_.labels || (im.has_part && im.has_instance));
      }
      if (!ok) {
        ++it;
        continue;
      }
      const std::int64_t s = it->first;
      ++it;
      complete(s);
      it = pending_.upper_bound(s);
    }
  }
  return n;
}

void EpisodeRecorder::complete(std::int64_t stamp) {
  // Older stamps still incomplete will never be used.
  for (auto it = pending_.begin(); it != pending_.end() && it->first < stamp;) {
    ++counts_.dropped_incomplete;
    it = pending_.erase(it);
  }
  auto node = pending_.extract(stamp);
  Frame f = std::move(*node.mapped());
  if (!current_.empty()) {
    const double gap = 1e-9 * static_cast<double>(f.stamp - current_.back().stamp);
    if (gap <= 0.0 || gap > config_.episode_gap_s) close_current();
  }
  for (const auto& r : impl_->views) {
    f.k.push_back(*r.k);
    f.w2c.push_back(*r.w2c);
  }
  f.base = *impl_->base_pose;
  current_.push_back(std::move(f));
  ++counts_.frames;
}

void EpisodeRecorder::close_current() {
  if (current_.empty()) return;
  finished_.push_back(build(current_));
  current_.clear();
  ++counts_.episodes;
}

Episode EpisodeRecorder::take_episode(bool final) {
  if (finished_.empty() && final) close_current();
  if (finished_.empty()) return {};
  Episode e = std::move(finished_.front());
  finished_.pop_front();
  return e;
}

Episode EpisodeRecorder::build(std::vector<Frame>& frames) {
  const int arm = config_.arm_joints, dof = config_.joint_count;
  Episode e;
  e.frames = static_cast<std::int64_t>(frames.size());
  e.height = config_.height;
  e.width = config_.width;
  e.arms = 1;
  e.sim = config_.sim;
  e.joint_pos_dim = arm + 1;
  e.joint_action_dim = arm + 1;
  e.full_joint_pos_dim = dof;
  e.joint_vel_dim = dof;
  e.ee_vel_dim = 6;
  e.views.resize(config_.views.size());
  for (std::size_t v = 0; v < e.views.size(); ++v) e.views[v].name = config_.views[v];
  auto width_of = [&](const Frame& f) {
    double wsum = 0.0;
    for (int j = arm; j < dof; ++j) wsum += f.q[static_cast<std::size_t>(j)];
    return wsum;
  };
  // The newest chunk computed at or before t with a step due at t.
  auto due = [&](double t) -> const ArmTarget* {
    for (auto it = chunks_.rbegin(); it != chunks_.rend(); ++it) {
      if (it->stamp > t + 1e-6) continue;
      const int k = it->step_at(t + 1e-6);
      if (k >= 0) return &it->at(k, 0);
    }
    return nullptr;
  };
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Frame& f = frames[i];
    const double t = 1e-9 * static_cast<double>(f.stamp);
    const double width = width_of(f);
    e.joint_pos.insert(e.joint_pos.end(), f.q.begin(), f.q.begin() + arm);
    e.joint_pos.push_back(width);
    const Frame& next = frames[std::min(i + 1, frames.size() - 1)];
    e.joint_action.insert(e.joint_action.end(), next.q.begin(), next.q.begin() + arm);
    e.joint_action.push_back(width_of(next));
    e.full_joint_pos.insert(e.full_joint_pos.end(), f.q.begin(), f.q.end());
    e.joint_vel.insert(e.joint_vel.end(), f.qd.begin(), f.qd.end());
    push_pose7(e.ee_pos, f.ee, width);
    if (i == 0) {
      e.ee_vel.insert(e.ee_vel.end(), 6, 0.0);
    } else {
      const Frame& prev = frames[i - 1];
      const double dt = 1e-9 * static_cast<double>(f.stamp - prev.stamp);
      const Eigen::Vector3d lin = (f.ee.translation() - prev.ee.translation()) / dt;
      const Eigen::AngleAxisd aa(f.ee.linear() * prev.ee.linear().transpose());
      const Eigen::Vector3d ang = aa.axis() * aa.angle() / dt;
      e.ee_vel.insert(e.ee_vel.end(), {lin.x(), lin.y(), lin.z(), ang.x(), ang.y(), ang.z()});
    }
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) e.robot_base_pose_in_world.push_back(f.base.matrix()(r, c));
    }
    if (const ArmTarget* a = due(t)) {
      Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
      const auto& o = a->orientation_xyzw;
      p.linear() = Eigen::Quaterniond(o[3], o[0], o[1], o[2]).normalized().toRotationMatrix();
      p.translation() = Eigen::Vector3d(a->position[0], a->position[1], a->position[2]);
      push_pose7(e.cartesian_action, p, a->gripper);
    } else {
      push_pose7(e.cartesian_action, f.ee, width);
    }
    for (std::size_t v = 0; v < e.views.size(); ++v) {
      EpisodeView& ev = e.views[v];
      const Frame::ViewImages& im = f.views[v];
      ev.color.insert(ev.color.end(), im.color.begin(), im.color.end());
      ev.depth.insert(ev.depth.end(), im.depth.begin(), im.depth.end());
      ev.intrinsic.insert(ev.intrinsic.end(), f.k[v].begin(), f.k[v].end());
      ev.extrinsic.insert(ev.extrinsic.end(), f.w2c[v].begin(), f.w2c[v].end());
      if (config_.labels) {
        ev.part_labels.insert(ev.part_labels.end(), im.part.begin(), im.part.end());
        ev.instance_labels.insert(ev.instance_labels.end(), im.instance.begin(), im.instance.end());
      }
    }
  }
  // Chunks computed before this episode's last frame are no longer needed.
  const double last = 1e-9 * static_cast<double>(frames.back().stamp);
  std::erase_if(chunks_, [&](const ActionChunk& c) { return c.stamp <= last + 1e-6; });
  e.validate("record");
  return e;
}

}  // namespace gendp::dds
