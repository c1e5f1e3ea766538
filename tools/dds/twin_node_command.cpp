// gendp twin-node --task hang_mug --seed S [--episodes N] [--split test] [--domain D]
//                 [--loopback] [--step-timeout-ms 200] [--no-labels]
// The Bullet twin as the robot over Cyclone DDS: per 10 Hz step it renders and publishes the
// 4 camera streams (colour, depth, and the twin's label images for the simulated backbone),
// the joint states and the TCP pose, all stamped with simulation time; camera info, camera
// poses and the robot base pose once per episode (transient local). It then waits (wall
// clock, up to --step-timeout-ms) for an action chunk from `gendp deploy` whose steps cover
// this instant, and executes the due step through the twin's 50 Hz controller
// (platform/dds/arm_bridge.h: validated, watchdog); with none it holds position. The
// simulation advances in lock step with the policy, so a slow policy slows the twin instead
// of changing the result. Prints each episode's success and the bridge's counts.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>

#include "core/init_error.h"
#include "platform/dds/arm_bridge.h"
#include "platform/dds/camera_messages.h"
#include "platform/dds/dds_participant.h"
#include "platform/dds/twin/twin_arm.h"
#include "sim_bullet/task_hang_mug.h"
#include "sim_bullet/twin_cameras.h"

namespace gendp::tools {
namespace {

struct TwinNodeArgs {
  std::string task = "hang_mug", split = "test";
  std::uint64_t seed = 0;
  int episodes = 1;
  std::uint32_t domain = 0;
  bool loopback = false, no_labels = false;
  double step_timeout_ms = 200.0, connect_s = 60.0;
};

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

dds::ImageMsg image(std::uint32_t h, std::uint32_t w, char* encoding, std::uint32_t bpp,
                    const void* data, double stamp, char* frame) {
  dds::ImageMsg m{};
  m.header.stamp = dds::to_time_msg(stamp);
  m.header.frame_id = frame;
  m.height = h;
  m.width = w;
  m.encoding = encoding;
  m.step = w * bpp;
  m.data._length = m.data._maximum = h * w * bpp;
  m.data._buffer = static_cast<std::uint8_t*>(const_cast<void*>(data));
  return m;
}

dds::PoseStampedMsg pose_msg(const Eigen::Isometry3d& t, double stamp, char* frame) {
  const Eigen::Quaterniond q(t.linear());
  dds::PoseStampedMsg p{};
  p.header.stamp = dds::to_time_msg(stamp);
  p.header.frame_id = frame;
  p.pose.position = {t.translation().x(), t.translation().y(), t.translation().z()};
  p.pose.orientation = {q.x(), q.y(), q.z(), q.w()};
  return p;
}

void run_twin_node(const TwinNodeArgs& a) {
  if (a.episodes < 1) throw InitError("--episodes must be >= 1");
  sim::TaskConfig tc;
  tc.split = a.split;
  auto task = sim::make_task(a.task, tc);
  sim::TwinCameras cams(sim::default_robot_urdf(), sim::CameraRigConfig{}, sim::RasterizerConfig{});
  std::unique_ptr<dds::DdsDomain> domain;
  if (a.loopback) domain = std::make_unique<dds::DdsDomain>(a.domain, dds::loopback_config_xml());
  dds::DdsParticipant p(a.domain);
  using W = dds::DdsWriter<dds::ImageMsg>;
  struct ViewWriters {
    std::unique_ptr<W> color, depth, part, instance;
    std::unique_ptr<dds::DdsWriter<dds::CameraInfoMsg>> info;
    std::unique_ptr<dds::DdsWriter<dds::PoseStampedMsg>> pose;
    dds::CameraInfoMessage info_msg;
  };
  std::vector<ViewWriters> views(cams.cameras().size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    const std::string& name = cams.cameras()[v].name;
    views[v].color =
        std::make_unique<W>(p, dds::image_topic(name, dds::ImageStream::kColor), dds::image_qos());
    views[v].depth =
        std::make_unique<W>(p, dds::image_topic(name, dds::ImageStream::kDepth), dds::image_qos());
    if (!a.no_labels) {
      views[v].part = std::make_unique<W>(p, dds::image_topic(name, dds::ImageStream::kPartLabel),
                                          dds::image_qos());
      views[v].instance = std::make_unique<W>(
          p, dds::image_topic(name, dds::ImageStream::kInstanceLabel), dds::image_qos());
    }
    views[v].info = std::make_unique<dds::DdsWriter<dds::CameraInfoMsg>>(
        p, dds::camera_info_topic(name), dds::camera_info_qos());
    views[v].pose = std::make_unique<dds::DdsWriter<dds::PoseStampedMsg>>(
        p, dds::camera_pose_topic(name), dds::camera_info_qos());
  }
  dds::DdsWriter<dds::JointStateMsg> joints_w(p, dds::kJointStatesTopic, dds::state_qos());
  dds::DdsWriter<dds::PoseStampedMsg> ee_w(p, dds::kEePoseTopic, dds::state_qos());
  dds::DdsWriter<dds::PoseStampedMsg> base_w(p, dds::kRobotBasePoseTopic, dds::camera_info_qos());
  dds::TwinArm arm(*task);
  dds::ArmBridgeConfig bc;
  bc.hold_timeout_s = 1e-3 * a.step_timeout_ms;
  bc.limits.gripper_max = task->robot().max_gripper_width() + 1e-3;
  dds::ArmBridgeNode bridge_node(p, arm, bc);
  dds::ArmBridge& bridge = bridge_node.bridge();
  char world[] = "world", rgb8[] = "rgb8", mono16[] = "16UC1";
  std::printf("twin-node: %s (%s split) on DDS domain %u; waiting for gendp deploy\n",
              a.task.c_str(), a.split.c_str(), a.domain);
  if (!joints_w.wait_for_readers(1, a.connect_s)) {
    throw InitError("twin-node: no subscriber of " + std::string(dds::kJointStatesTopic) +
                    " within " + std::to_string(a.connect_s) + " s");
  }
  int successes = 0;
  for (int e = 0; e < a.episodes; ++e) {
    const std::uint64_t seed = a.seed + static_cast<std::uint64_t>(e);
    task->reset(seed);
    cams.begin_episode(*task, seed);
    const double t_ep = 1000.0 * e;  // episodes' stamps never go back in time
    const Eigen::Isometry3d base = sim::to_isometry(task->robot_base());
    base_w.write(pose_msg(base, t_ep, world));
    for (std::size_t v = 0; v < views.size(); ++v) {
      const sim::CameraModel& c = cams.cameras()[v];
      views[v].info_msg.set(c.intrinsic_matrix(), c.height, c.width, t_ep);
      views[v].info->write(views[v].info_msg.msg());
      views[v].pose->write(dds::camera_pose_message(c.extrinsic_matrix(), t_ep, world));
    }
    while (!task->done()) {
      const double t = t_ep + 0.1 * task->steps_taken();
      cams.render(*task);
      for (std::size_t v = 0; v < views.size(); ++v) {
        const sim::RenderedView& r = cams.latest(v);
        const auto h = static_cast<std::uint32_t>(r.height),
                   w = static_cast<std::uint32_t>(r.width);
        views[v].color->write(image(h, w, rgb8, 3, r.rgb.data(), t, world));
        views[v].depth->write(image(h, w, mono16, 2, r.depth_mm.data(), t, world));
        if (views[v].part) {
          views[v].part->write(image(h, w, mono16, 2, r.part.data(), t, world));
          views[v].instance->write(image(h, w, mono16, 2, r.instance.data(), t, world));
        }
      }
      const dds::ArmState s = arm.state();
      dds::JointStateMsg js{};
      js.header.stamp = dds::to_time_msg(t);
      js.position._length = js.position._maximum = static_cast<std::uint32_t>(s.position.size());
      js.position._buffer = const_cast<double*>(s.position.data());
      js.velocity._length = js.velocity._maximum = static_cast<std::uint32_t>(s.velocity.size());
      js.velocity._buffer = const_cast<double*>(s.velocity.data());
      joints_w.write(js);
      Eigen::Isometry3d tcp = task->controller().tcp_pose();
      ee_w.write(pose_msg(tcp, t, world));
      // Lock step: wait for a chunk computed from this instant (or the timeout), then act.
      const double wait_end = now_s() + bc.hold_timeout_s;
      for (;;) {
        bridge_node.poll(now_s());
        const dds::ActionChunk* c = bridge.current();
        if (c && c->stamp >= t - 1e-6) break;
        const double left = wait_end - now_s();
        if (left <= 0) break;
        bridge_node.wait(std::min(left, 0.01));
      }
      bridge.tick(t, now_s());
    }
    const bool ok = task->success();
    successes += ok;
    std::printf(
        "twin-node episode seed %llu: %s after %d steps; bridge: executed %lld, held %lld; "
        "chunks %s\n",
        static_cast<unsigned long long>(seed), ok ? "SUCCESS" : "failure", task->steps_taken(),
        static_cast<long long>(bridge.executed_ticks()),
        static_cast<long long>(bridge.held_ticks()), bridge.counts().report().c_str());
  }
  std::printf("twin-node: %d of %d episodes succeeded\n", successes, a.episodes);
}

}  // namespace

void register_twin_node_command(CLI::App& app) {
  auto args = std::make_shared<TwinNodeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "twin-node", "The Bullet twin as the robot over Cyclone DDS (cameras out, chunks in)");
  cmd->add_option("--task", args->task, "hang_mug or insert_pencil");
  cmd->add_option("--split", args->split, "instance split: train or test");
  cmd->add_option("--seed", args->seed, "first episode's seed");
  cmd->add_option("--episodes", args->episodes, "episodes (seeds seed, seed + 1, ...)");
  cmd->add_option("--domain", args->domain, "DDS domain id");
  cmd->add_flag("--loopback", args->loopback, "loopback-only DDS (no multicast; one machine)");
  cmd->add_option("--step-timeout-ms", args->step_timeout_ms,
                  "wall time to wait for a chunk per step; also the arm's hold watchdog");
  cmd->add_option("--connect", args->connect_s, "seconds to wait for a subscriber");
  cmd->add_flag("--no-labels", args->no_labels, "do not publish the twin's label images");
  cmd->callback([args] { run_twin_node(*args); });
}

}  // namespace gendp::tools
