#include "platform/dds/policy_node.h"

#include <chrono>
#include <cmath>
#include <cstring>

#include "core/init_error.h"
#include "platform/dds/camera_messages.h"

namespace gendp::dds {

struct PolicyNode::Stream {
  std::unique_ptr<DdsReader<ImageMsg>> image;
  std::unique_ptr<DdsReader<JointStateMsg>> joints;
  ImageExpectation expect;
  std::vector<std::uint8_t> bytes;
  std::vector<double> q;
  double stamp = NAN;
};

struct PolicyNode::View {
  std::string name;
  Stream color, depth, part, instance;
  std::unique_ptr<DdsReader<CameraInfoMsg>> info;
  std::unique_ptr<DdsReader<PoseStampedMsg>> pose;
  std::optional<Matrix3Rows> k;
  std::optional<Matrix4Rows> w2c;
  std::optional<CameraModel> camera;
};

PolicyNode::PolicyNode(const DdsParticipant& participant, const PolicyNodeConfig& config,
                       ObservationPipeline& pipeline, const PolicyModel& model, PolicyData& data,
                       Executor& executor)
    : config_(config), pipeline_(pipeline), model_(model), data_(data), executor_(executor) {
  if (config_.views.empty()) throw InitError("deploy: no camera views configured");
  if (model.config().privileged != PrivilegedState::kNone) {
    throw InitError(std::string("deploy: the policy is conditioned on privileged twin state (") +
                    privileged_state_name(model.config().privileged) +
                    "), which a robot does not observe; it runs only in the twin (gendp eval)");
  }
  if (config_.height <= 0 || config_.width <= 0) throw InitError("deploy: image size must be > 0");
  if (config_.replan_every <= 0) config_.replan_every = model.config().n_action_steps;
  if (config_.model_positions <= 0) config_.model_positions = config_.joint_dof;
  if (config_.model_positions > config_.joint_dof) {
    throw InitError("deploy: the robot description needs " +
                    std::to_string(config_.model_positions) +
                    " joint positions, rt/joint_states "
                    "is configured with " +
                    std::to_string(config_.joint_dof));
  }
  auto open_image = [](Stream& s, const DdsParticipant& p, const std::string& topic, int h, int w,
                       const char* encoding) {
    s.image = std::make_unique<DdsReader<ImageMsg>>(p, topic, image_qos());
    s.expect = {static_cast<std::uint32_t>(h), static_cast<std::uint32_t>(w), encoding};
    s.bytes.resize(static_cast<std::size_t>(h) * w * bytes_per_pixel(encoding));
  };
  for (const std::string& v : config_.views) {
    auto view = std::make_unique<View>();
    view->name = v;
    open_image(view->color, participant, image_topic(v, ImageStream::kColor), config_.height,
               config_.width, "rgb8");
    open_image(view->depth, participant, image_topic(v, ImageStream::kDepth), config_.height,
               config_.width, "16UC1");
    required_.push_back(&view->color);
    required_.push_back(&view->depth);
    if (config_.labels) {
      open_image(view->part, participant, image_topic(v, ImageStream::kPartLabel), config_.height,
                 config_.width, "16UC1");
      open_image(view->instance, participant, image_topic(v, ImageStream::kInstanceLabel),
                 config_.height, config_.width, "16UC1");
      required_.push_back(&view->part);
      required_.push_back(&view->instance);
    }
    view->info = std::make_unique<DdsReader<CameraInfoMsg>>(participant, camera_info_topic(v),
                                                            camera_info_qos());
    view->pose = std::make_unique<DdsReader<PoseStampedMsg>>(participant, camera_pose_topic(v),
                                                             camera_info_qos());
    views_.push_back(std::move(view));
  }
  joints_ = std::make_unique<Stream>();
  joints_->joints =
      std::make_unique<DdsReader<JointStateMsg>>(participant, kJointStatesTopic, state_qos());
  joints_->q.resize(static_cast<std::size_t>(config_.joint_dof));
  required_.push_back(joints_.get());
  stamps_.resize(required_.size());
  q_.resize(static_cast<std::size_t>(config_.model_positions));
  obs_.resize(views_.size());
  const PolicyConfig& pc = model.config();
  history_.assign(static_cast<std::size_t>(pc.n_obs_steps),
                  std::vector<float>(static_cast<std::size_t>(pc.encoder.in_channels) *
                                     static_cast<std::size_t>(pc.encoder.num_points)));
  writer_ =
      std::make_unique<DdsWriter<ActionChunkMsg>>(participant, kActionChunkTopic, action_qos());
}

PolicyNode::~PolicyNode() = default;

bool PolicyNode::cameras_ready() const {
  for (const auto& v : views_) {
    if (!v->camera) return false;
  }
  return true;
}

int PolicyNode::poll() {
  int n = 0;
  auto take_image = [&](Stream& s) {
    if (!s.image) return;
    n += s.image->take([&](const ImageMsg& m, const dds_sample_info_t&) {
      const Verdict v = validate_image(m, s.expect);
      rejects_.add(v);
      if (!v.ok) return;
      std::memcpy(s.bytes.data(), m.data._buffer, s.bytes.size());
      s.stamp = to_seconds(m.header.stamp);
    });
  };
  for (auto& vp : views_) {
    View& v = *vp;
    take_image(v.color);
    take_image(v.depth);
    take_image(v.part);
    take_image(v.instance);
    const int h = config_.height, w = config_.width;
    n += v.info->take([&](const CameraInfoMsg& m, const dds_sample_info_t&) {
      const Verdict vd =
          validate_camera_info(m, static_cast<std::uint32_t>(h), static_cast<std::uint32_t>(w));
      rejects_.add(vd);
      if (vd.ok) v.k = intrinsic_from(m);
    });
    n += v.pose->take([&](const PoseStampedMsg& m, const dds_sample_info_t&) {
      const Verdict vd = validate_pose(m);
      rejects_.add(vd);
      if (vd.ok) v.w2c = world_in_camera_from(m);
    });
    if (v.k && v.w2c && !v.camera) {
      if (camera_matrices_error(v.name, *v.k, *v.w2c).empty()) {
        v.camera = CameraModel::make(v.name, *v.k, *v.w2c, w, h);
      } else {
        rejects_.add(Verdict::reject(RejectReason::kBadValue, "camera_info+pose"));
        v.k.reset();
        v.w2c.reset();
      }
    }
  }
  n += joints_->joints->take([&](const JointStateMsg& m, const dds_sample_info_t&) {
    const Verdict v = validate_joint_state(m, static_cast<std::uint32_t>(config_.joint_dof));
    rejects_.add(v);
    if (!v.ok) return;
    std::memcpy(joints_->q.data(), m.position._buffer, joints_->q.size() * sizeof(double));
    joints_->stamp = to_seconds(m.header.stamp);
  });
  return n;
}

NodeStep PolicyNode::step(double wall_now) {
  // Until every view's calibration arrived no instant is decided (a late camera_info must not
  // turn the first instants into skipped ones: the twin waits for their chunks).
  if (!cameras_ready()) return NodeStep::kWaiting;
  double newest = -1e300;
  for (std::size_t i = 0; i < required_.size(); ++i) {
    stamps_[i] = required_[i]->stamp;
    if (std::isfinite(stamps_[i]) && stamps_[i] > newest) newest = stamps_[i];
  }
  // A restarted robot clock: every stream has gone back by more than the episode gap.
  const bool restarted = episode_ >= 0 && newest < last_instant_ - config_.episode_gap_s;
  if (!(newest > last_instant_) && !restarted) return NodeStep::kNothingNew;
  if (restarted) pending_open_ = false;
  NodeStep out = NodeStep::kWaiting;
  if (pending_open_ && newest > pending_ + config_.sync.max_skew_s) {
    // A newer instant started before the pending one completed: the pending one is skipped.
    SyncDecision d;
    d.result = SyncResult::kSkew;
    sync_.add(d);
    pending_open_ = false;
    out = NodeStep::kSkipped;
  }
  if (!pending_open_) {
    pending_ = newest;
    pending_since_ = wall_now;
    pending_open_ = true;
  }
  bool complete = true;
  for (double s : stamps_)
    complete = complete && std::isfinite(s) && newest - s <= config_.sync.max_skew_s;
  if (complete || wall_now - pending_since_ > config_.grace_s) evaluate(newest, wall_now, out);
  return out;
}

void PolicyNode::begin_episode(double instant) {
  ++episode_;
  episode_start_ = instant;
  history_count_ = 0;
  have_plan_ = false;
  plan_offset_ = 0;
}

void PolicyNode::evaluate(double instant, double /*wall_now*/, NodeStep& out) {
  pending_open_ = false;
  if (episode_ < 0 || std::fabs(instant - last_instant_) > config_.episode_gap_s) {
    begin_episode(instant);
  }
  last_instant_ = instant;
  SyncDecision d = check_views(stamps_, instant, config_.sync);
  if (d.result == SyncResult::kOk && !cameras_ready()) {
    d.result = SyncResult::kMissing;
  }
  sync_.add(d);
  if (d.result != SyncResult::kOk) {
    out = NodeStep::kSkipped;
    return;
  }
  out = run_step(instant);
}

NodeStep PolicyNode::run_step(double instant) {
  using clock = std::chrono::steady_clock;
  const int h = config_.height, w = config_.width;
  for (std::size_t v = 0; v < views_.size(); ++v) {
    View& view = *views_[v];
    ObservationView& o = obs_[v];
    o.color = {view.color.bytes.data(), h, w};
    o.depth = {reinterpret_cast<const std::uint16_t*>(view.depth.bytes.data()), h, w};
    if (config_.labels) {
      o.part_labels = {reinterpret_cast<const std::uint16_t*>(view.part.bytes.data()), h, w};
      o.instance_labels = {reinterpret_cast<const std::uint16_t*>(view.instance.bytes.data()), h,
                           w};
    }
    o.camera = &*view.camera;
  }
  std::copy(joints_->q.begin(), joints_->q.begin() + config_.model_positions, q_.begin());
  const auto t0 = clock::now();
  const StepStatus fs = pipeline_.step(obs_, q_);
  const auto t1 = clock::now();
  last_field_ms_ = std::chrono::duration<double, std::milli>(t1 - t0).count();
  if (!fs.ok()) {
    ++errors_;
    return NodeStep::kFieldError;
  }
  // Frame history, oldest first; the first frame fills it (Diffusion Policy's padding).
  const auto field = pipeline_.output();
  if (history_count_ == 0) {
    for (auto& f : history_) std::copy(field.begin(), field.end(), f.begin());
  } else {
    std::rotate(history_.begin(), history_.begin() + 1, history_.end());
    std::copy(field.begin(), field.end(), history_.back().begin());
  }
  ++history_count_;

  const PolicyConfig& pc = model_.config();
  if (!have_plan_ || plan_offset_ + 1 >= config_.replan_every ||
      plan_offset_ + 1 >= plan_.horizon) {
    std::vector<const float*> frames;
    for (const auto& f : history_) frames.push_back(f.data());
    const auto t2 = clock::now();
    const auto step_index = static_cast<std::uint64_t>(
        std::llround((instant - episode_start_) / config_.step_period_s));
    const std::uint64_t noise_seed =
        (config_.seed + static_cast<std::uint64_t>(episode_)) * 1009 + step_index;
    const StepStatus ps = policy_step(model_, data_, frames, noise_seed, executor_);
    last_policy_ms_ = std::chrono::duration<double, std::milli>(clock::now() - t2).count();
    if (!ps.ok()) {
      ++errors_;
      return NodeStep::kPolicyError;
    }
    ++policy_steps_;
    const auto rows = data_.execute_decoded();
    plan_.arms = pc.arms;
    plan_.horizon = static_cast<int>(rows.size()) / pc.arms;
    plan_.step_period = config_.step_period_s;
    plan_.stamp = instant;
    plan_.execution_start = instant;
    plan_.steps.resize(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) plan_.steps[i] = to_arm_target(rows[i]);
    plan_offset_ = 0;
    have_plan_ = true;
  } else {
    ++plan_offset_;
  }
  // The rows still due, from this instant.
  ActionChunk c;
  c.stamp = instant;
  c.sequence_id = ++sequence_;
  c.arms = plan_.arms;
  c.horizon = plan_.horizon - plan_offset_;
  c.execution_start = instant;
  c.step_period = plan_.step_period;
  c.steps.assign(plan_.steps.begin() + plan_offset_ * plan_.arms, plan_.steps.end());
  out_.set(c);
  writer_->write(out_.msg());
  ++chunks_;
  return NodeStep::kPublished;
}

std::string PolicyNode::report() const {
  return "instants " + sync_.report() + "; policy steps " + std::to_string(policy_steps_) +
         ", chunks published " + std::to_string(chunks_) + ", errors " + std::to_string(errors_) +
         "; messages " + rejects_.report();
}

}  // namespace gendp::dds
