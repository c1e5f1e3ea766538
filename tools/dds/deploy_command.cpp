// gendp deploy --policy FILE [--config YAML --set k=v] [--domain N] [--loopback] [--seconds S]
// The policy side of the DDS bridge (platform/dds/policy_node.h): waits for the robot base
// pose (rt/robot_base_pose) and every camera's info and pose, then takes the views of each
// instant, runs the task's observation pipeline and the static policy step, and publishes
// action chunks on rt/gendp/action_chunk. The task config is the one stored in the policy
// file's metadata by `gendp train` unless --config names one. Ctrl-C or --seconds ends it;
// the counts (used / skipped instants, rejected messages) are printed at the end.
#include <CLI/CLI.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <thread>

#include "core/init_error.h"
#include "core/robot_model.h"
#include "platform/dds/dds_participant.h"
#include "platform/dds/message_validation.h"
#include "platform/dds/policy_node.h"
#include "platform/thread_pool.h"
#include "support/policy_bundle.h"
#include "support/task_config.h"

namespace gendp::tools {
namespace {

struct DeployArgs {
  std::string policy, config;
  std::vector<std::string> overrides;
  std::uint32_t domain = 0;
  bool loopback = false;
  double seconds = 0.0, max_skew_ms = 20.0, max_age_ms = 250.0, wait_s = 30.0;
  std::uint64_t seed = 0;
  int threads = 0, joint_states = 0;
};

volatile std::sig_atomic_t g_deploy_stop = 0;  // set by SIGINT only (async-signal-safe)
extern "C" void on_deploy_sigint(int) {
  g_deploy_stop = 1;
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The policy and its task config: the file's own (gendp train's metadata, through the shared
// loader) or --config's.
PolicyBundle bundle_from(const DeployArgs& a) {
  if (a.config.empty()) return load_policy_bundle(a.policy, a.threads);
  PolicyBundle b;
  b.path = a.policy;
  b.task = load_task_config(a.config, a.overrides);
  if (a.threads > 0) b.task.policy.threads = a.threads;
  b.model = PolicyModel::load(a.policy, b.task.policy);
  return b;
}

// Positions a driver publishes on rt/joint_states for this description: its positions plus
// the mimic-driven joints (a Franka: 7 arm joints, both fingers).
int published_joints(const RobotModel& m) {
  int n = m.num_positions();
  for (int l = 1; l < m.num_links(); ++l) n += m.link_joint(l).mimic ? 1 : 0;
  return n;
}

void run_deploy(const DeployArgs& a) {
  if (a.config.empty() && !a.overrides.empty()) {
    throw InitError("gendp deploy: --set needs --config (the policy file's config is used as is)");
  }
  PolicyBundle bundle = bundle_from(a);
  TaskConfig& task = bundle.task;
  if (task.policy.arms != 1) throw InitError("gendp deploy: only one arm is supported so far");
  const PolicyModel& model = *bundle.model;
  std::unique_ptr<dds::DdsDomain> domain;
  if (a.loopback) domain = std::make_unique<dds::DdsDomain>(a.domain, dds::loopback_config_xml());
  dds::DdsParticipant participant(a.domain);

  // The robot's base pose comes from the arm side (transient local).
  dds::DdsReader<dds::PoseStampedMsg> base_reader(participant, dds::kRobotBasePoseTopic,
                                                  dds::camera_info_qos());
  std::optional<Eigen::Isometry3d> base;
  const double wait_end = now_s() + a.wait_s;
  while (!base && now_s() < wait_end && !g_deploy_stop) {
    base_reader.wait(0.1);
    base_reader.take([&](const dds::PoseStampedMsg& m, const dds_sample_info_t&) {
      if (!dds::validate_pose(m).ok) return;
      Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
      const auto& o = m.pose.orientation;
      t.linear() = Eigen::Quaterniond(o.w, o.x, o.y, o.z).normalized().toRotationMatrix();
      t.translation() = Eigen::Vector3d(m.pose.position.x, m.pose.position.y, m.pose.position.z);
      base = t;
    });
  }
  if (!base) {
    throw InitError("gendp deploy: no valid " + std::string(dds::kRobotBasePoseTopic) + " within " +
                    std::to_string(a.wait_s) + " s on DDS domain " + std::to_string(a.domain));
  }
  auto robot =
      std::make_shared<const RobotModel>(RobotModel::from_urdf_file(task.field.robot.urdf));
  const RobotSet robots(std::vector<ArmPlacement>{{"arm0", robot, *base}});
  BackboneInstance backbone = task.make_backbone();
  ObservationPipeline pipeline(task.field.pipeline, robots, backbone.backbone.get(), task.refs);
  PolicyData data(model);
  ThreadPool pool(std::max(1, task.policy.threads));

  const SemanticFieldConfig& fc = task.field.pipeline.field;
  dds::PolicyNodeConfig nc;
  nc.views = fc.views;
  nc.height = fc.image_height;
  nc.width = fc.image_width;
  nc.labels = task.backbone && task.backbone->kind == "twin-parts";
  nc.model_positions = robots.num_positions();
  nc.joint_dof = a.joint_states > 0 ? a.joint_states : published_joints(*robot);
  nc.sync = {1e-3 * a.max_skew_ms, 1e-3 * a.max_age_ms};
  nc.seed = a.seed;
  dds::PolicyNode node(participant, nc, pipeline, model, data, pool);
  std::printf("deploy: %s (%s, backbone %s) on DDS domain %u, %zu views; waiting for cameras\n",
              a.policy.c_str(), task.task.c_str(), task.backbone_label().c_str(), a.domain,
              nc.views.size());
  if (!bundle.camera_rig.empty()) {
    // A twin stand-in must render the cameras the policy learned from (gendp twin-node
    // --camera-rig); a real robot's are whatever its calibration messages say.
    std::printf("deploy: the policy's demonstrations were rendered by the twin's %s camera rig\n",
                bundle.camera_rig.c_str());
  }
  std::fflush(stdout);
  auto previous = std::signal(SIGINT, on_deploy_sigint);
  const double t0 = now_s();
  std::int64_t last_report = 0;
  while (!g_deploy_stop && (a.seconds <= 0.0 || now_s() - t0 < a.seconds)) {
    node.poll();
    node.step(now_s());
    if (node.policy_steps() >= last_report + 50) {
      last_report = node.policy_steps();
      std::printf("deploy: %s; last field %.1f ms, policy %.1f ms\n", node.report().c_str(),
                  node.last_field_ms(), node.last_policy_ms());
      std::fflush(stdout);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::signal(SIGINT, previous);
  std::printf("deploy finished: %s\n", node.report().c_str());
}

}  // namespace

void register_deploy_command(CLI::App& app) {
  auto args = std::make_shared<DeployArgs>();
  CLI::App* cmd = app.add_subcommand(
      "deploy", "Run a policy over Cyclone DDS: views in, action chunks out (platform/dds)");
  cmd->add_option("--policy", args->policy, "policy weight file (gendp train's export)")
      ->required();
  cmd->add_option("--config", args->config, "task config (default: the policy file's own)");
  cmd->add_option("--set", args->overrides, "key=value override of --config");
  cmd->add_option("--domain", args->domain, "DDS domain id");
  cmd->add_flag("--loopback", args->loopback, "loopback-only DDS (no multicast; one machine)");
  cmd->add_option("--seconds", args->seconds, "stop after this long (0: until Ctrl-C)");
  cmd->add_option("--max-skew-ms", args->max_skew_ms, "views further apart are not used");
  cmd->add_option("--max-age-ms", args->max_age_ms, "views older than this are not used");
  cmd->add_option("--wait", args->wait_s, "seconds to wait for the robot base pose");
  cmd->add_option("--seed", args->seed,
                  "the first episode's seed: step noise (seed + episode) * 1009 + step index, as "
                  "gendp eval (run the twin-node with the same --seed)");
  cmd->add_option("--threads", args->threads,
                  "policy / pipeline threads (default: the config's policy.threads)");
  cmd->add_option("--joint-states", args->joint_states,
                  "positions on rt/joint_states (default: the URDF's joints incl. mimic ones)");
  cmd->callback([args] { run_deploy(*args); });
}

}  // namespace gendp::tools
