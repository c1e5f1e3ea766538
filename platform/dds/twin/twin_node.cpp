#include "platform/dds/twin/twin_node.h"

#include <algorithm>
#include <chrono>

#include "core/init_error.h"
#include "platform/dds/camera_messages.h"
#include "platform/dds/twin/twin_arm.h"
#include "sim_bullet/task_hang_mug.h"
#include "sim_bullet/twin_cameras.h"

namespace gendp::dds {
namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

ImageMsg image(std::uint32_t h, std::uint32_t w, char* encoding, std::uint32_t bpp,
               const void* data, double stamp, char* frame) {
  ImageMsg m{};
  m.header.stamp = to_time_msg(stamp);
  m.header.frame_id = frame;
  m.height = h;
  m.width = w;
  m.encoding = encoding;
  m.step = w * bpp;
  m.data._length = m.data._maximum = h * w * bpp;
  m.data._buffer = static_cast<std::uint8_t*>(const_cast<void*>(data));
  return m;
}

PoseStampedMsg pose_msg(const Eigen::Isometry3d& t, double stamp, char* frame) {
  const Eigen::Quaterniond q(t.linear());
  PoseStampedMsg p{};
  p.header.stamp = to_time_msg(stamp);
  p.header.frame_id = frame;
  p.pose.position = {t.translation().x(), t.translation().y(), t.translation().z()};
  p.pose.orientation = {q.x(), q.y(), q.z(), q.w()};
  return p;
}

sim::TaskConfig task_config(const TwinNodeConfig& c) {
  sim::TaskConfig tc;
  tc.split = c.split;
  tc.fixture = c.fixture;
  tc.object_yaw = c.object_yaw;
  if (c.max_steps > 0) tc.max_steps = c.max_steps;
  return tc;
}

}  // namespace

struct TwinNode::Impl {
  using W = DdsWriter<ImageMsg>;
  struct ViewWriters {
    std::unique_ptr<W> color, depth, part, instance;
    std::unique_ptr<DdsWriter<CameraInfoMsg>> info;
    std::unique_ptr<DdsWriter<PoseStampedMsg>> pose;
    CameraInfoMessage info_msg;
  };
  Impl(const DdsParticipant& p, const TwinNodeConfig& c)
      : config(c),
        task(sim::make_task(c.task, task_config(c))),
        cams(sim::default_robot_urdf(), sim::camera_rig_preset(c.camera_rig),
             sim::RasterizerConfig{}),
        joints_w(p, kJointStatesTopic, state_qos()),
        ee_w(p, kEePoseTopic, state_qos()),
        base_w(p, kRobotBasePoseTopic, camera_info_qos()),
        arm(*task),
        bridge_node(p, arm, bridge_config(c, *task)) {
    views.resize(cams.cameras().size());
    for (std::size_t v = 0; v < views.size(); ++v) {
      const std::string& name = cams.cameras()[v].name;
      views[v].color = std::make_unique<W>(p, image_topic(name, ImageStream::kColor), image_qos());
      views[v].depth = std::make_unique<W>(p, image_topic(name, ImageStream::kDepth), image_qos());
      if (c.labels) {
        views[v].part =
            std::make_unique<W>(p, image_topic(name, ImageStream::kPartLabel), image_qos());
        views[v].instance =
            std::make_unique<W>(p, image_topic(name, ImageStream::kInstanceLabel), image_qos());
      }
      views[v].info =
          std::make_unique<DdsWriter<CameraInfoMsg>>(p, camera_info_topic(name), camera_info_qos());
      views[v].pose = std::make_unique<DdsWriter<PoseStampedMsg>>(p, camera_pose_topic(name),
                                                                  camera_info_qos());
    }
  }
  static ArmBridgeConfig bridge_config(const TwinNodeConfig& c, sim::Task& task) {
    task.reset(0);  // the robot exists once a scene is loaded
    ArmBridgeConfig bc;
    bc.hold_timeout_s = c.hold_timeout_s;
    bc.limits.gripper_max = task.robot().max_gripper_width() + 1e-3;
    return bc;
  }

  TwinNodeConfig config;
  std::unique_ptr<sim::Task> task;
  sim::TwinCameras cams;
  std::vector<ViewWriters> views;
  DdsWriter<JointStateMsg> joints_w;
  DdsWriter<PoseStampedMsg> ee_w, base_w;
  TwinArm arm;
  ArmBridgeNode bridge_node;
};

TwinNode::TwinNode(const DdsParticipant& participant, const TwinNodeConfig& config)
    : impl_(std::make_unique<Impl>(participant, config)) {}

TwinNode::~TwinNode() = default;

const ArmBridge& TwinNode::bridge() const {
  return impl_->bridge_node.bridge();
}

bool TwinNode::wait_for_subscriber(double timeout_s) {
  // The policy side subscribes the base pose first (it builds its robot model from it), then
  // the streams (run_episode waits for those).
  return impl_->base_w.wait_for_readers(1, timeout_s);
}

TwinEpisodeResult TwinNode::run_episode(std::uint64_t seed, int episode_index,
                                        const std::atomic<bool>* stop) {
  Impl& m = *impl_;
  sim::Task& task = *m.task;
  ArmBridge& bridge = m.bridge_node.bridge();
  char world[] = "world", rgb8[] = "rgb8", mono16[] = "16UC1";
  task.reset(seed);
  m.cams.begin_episode(task, seed);
  const double t_ep = 1000.0 * episode_index;
  const Eigen::Isometry3d base = sim::to_isometry(task.robot_base());
  m.base_w.write(pose_msg(base, t_ep, world));
  for (std::size_t v = 0; v < m.views.size(); ++v) {
    const sim::CameraModel& c = m.cams.cameras()[v];
    m.views[v].info_msg.set(c.intrinsic_matrix(), c.height, c.width, t_ep);
    m.views[v].info->write(m.views[v].info_msg.msg());
    m.views[v].pose->write(camera_pose_message(c.extrinsic_matrix(), t_ep, world));
  }
  // Every stream's subscriber is there before the first instant is published (a
  // late-joining subscriber would miss it: images are volatile).
  const double match_end = now_s() + m.config.first_chunk_timeout_s;
  auto matched = [&] {
    if (m.joints_w.matched_readers() < 1) return false;
    for (const auto& v : m.views) {
      if (v.color->matched_readers() < 1 || v.depth->matched_readers() < 1) return false;
      if (v.part && (v.part->matched_readers() < 1 || v.instance->matched_readers() < 1))
        return false;
    }
    return true;
  };
  while (!matched() && now_s() < match_end && !(stop && stop->load()))
    m.joints_w.wait_for_readers(1, 0.01);
  const std::int64_t executed0 = bridge.executed_ticks(), held0 = bridge.held_ticks(),
                     holds0 = bridge.watchdog_holds();
  while (!task.done() && !(stop && stop->load())) {
    const double t = t_ep + 0.1 * task.steps_taken();
    m.cams.render(task);
    for (std::size_t v = 0; v < m.views.size(); ++v) {
      const sim::RenderedView& r = m.cams.latest(v);
      const auto h = static_cast<std::uint32_t>(r.height), w = static_cast<std::uint32_t>(r.width);
      m.views[v].color->write(image(h, w, rgb8, 3, r.rgb.data(), t, world));
      m.views[v].depth->write(image(h, w, mono16, 2, r.depth_mm.data(), t, world));
      if (m.views[v].part) {
        m.views[v].part->write(image(h, w, mono16, 2, r.part.data(), t, world));
        m.views[v].instance->write(image(h, w, mono16, 2, r.instance.data(), t, world));
      }
    }
    const ArmState s = m.arm.state();
    JointStateMsg js{};
    std::vector<char*> names;
    for (const std::string& n : s.joint_names) names.push_back(const_cast<char*>(n.c_str()));
    js.header.stamp = to_time_msg(t);
    js.name._length = js.name._maximum = static_cast<std::uint32_t>(names.size());
    js.name._buffer = names.data();
    js.position._length = js.position._maximum = static_cast<std::uint32_t>(s.position.size());
    js.position._buffer = const_cast<double*>(s.position.data());
    js.velocity._length = js.velocity._maximum = static_cast<std::uint32_t>(s.velocity.size());
    js.velocity._buffer = const_cast<double*>(s.velocity.data());
    m.joints_w.write(js);
    m.ee_w.write(pose_msg(task.controller().tcp_pose(), t, world));
    // Lock step: wait for a chunk computed from this instant, within the watchdog.
    const double published = now_s();
    for (;;) {
      const double now = now_s();
      if (m.bridge_node.poll(now) > 0) {
        chunks_received_.store(bridge.counts().accepted());
      }
      const ActionChunk* c = bridge.current();
      if (c && c->stamp >= t - 1e-6) break;
      const ArmWatchdog& wd = bridge.watchdog();
      const double end = wd.any() ? wd.last_valid() + wd.timeout_s() + 1e-3
                                  : published + m.config.first_chunk_timeout_s;
      const double left = end - now;
      if (left <= 0 || (stop && stop->load())) break;
      m.bridge_node.wait(std::min(left, 0.005));
    }
    bridge.tick(t, now_s());
  }
  TwinEpisodeResult r;
  r.seed = seed;
  r.success = task.success();
  r.steps = task.steps_taken();
  r.executed = bridge.executed_ticks() - executed0;
  r.held = bridge.held_ticks() - held0;
  r.watchdog_holds = bridge.watchdog_holds() - holds0;
  r.max_hold_latency_s = bridge.max_hold_latency_s();
  r.chunk_counts = bridge.counts().report();
  const auto q = task.robot().arm_positions();
  r.final_arm_positions.assign(q.begin(), q.end());
  return r;
}

}  // namespace gendp::dds
