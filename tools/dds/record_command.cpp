// gendp record --config YAML [--set k=v] --out DIR [--episodes N] [--domain D] [--loopback]
//              [--idle S] [--sim]
// Demonstrations over Cyclone DDS into episode files (platform/dds/episode_recorder.h):
// subscribes the task's camera views (colour, depth, and the twin's label images when the
// config's backbone is twin-parts), camera info and poses, joint states, EE pose, robot base
// pose and the commanded action chunks, and writes DIR/episode_<k>.hdf5 in the authors'
// layout (k from the first free index), readable by `gendp train`. An episode ends when the
// stamps jump (the next episode began) or no complete frame came for --idle seconds; the
// command ends after --episodes episodes, or on Ctrl-C (the episode so far is written).
#include <CLI/CLI.hpp>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/init_error.h"
#include "core/robot_model.h"
#include "platform/dds/dds_participant.h"
#include "platform/dds/episode_recorder.h"
#include "platform/episode_file.h"
#include "support/command_args.h"
#include "support/task_config.h"

namespace gendp::tools {
namespace {

struct RecordArgs {
  std::string config, out;
  std::vector<std::string> overrides;
  int episodes = 1;
  std::uint32_t domain = 0;
  bool loopback = false, sim = false;
  double idle_s = 3.0;
};

volatile std::sig_atomic_t g_record_stop = 0;  // set by SIGINT only (async-signal-safe)
extern "C" void on_record_sigint(int) {
  g_record_stop = 1;
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::int64_t first_free_index(const std::string& dir) {
  std::int64_t k = 0;
  while (std::filesystem::exists(episode_path(dir, k))) ++k;
  return k;
}

void run_record(const RecordArgs& a) {
  if (a.episodes < 1) throw InitError("--episodes must be >= 1");
  if (!(a.idle_s > 0.0)) throw InitError("--idle must be > 0");
  require_writable_dir(a.out);
  const TaskConfig task = load_task_config(a.config, a.overrides);
  const SemanticFieldConfig& fc = task.field.pipeline.field;
  const RobotModel robot = RobotModel::from_urdf_file(task.field.robot.urdf);
  dds::EpisodeRecorderConfig rc;
  rc.views = fc.views;
  rc.height = fc.image_height;
  rc.width = fc.image_width;
  rc.labels = task.backbone && task.backbone->kind == "twin-parts";
  // rt/joint_states carries the description's joints incl. mimic ones (a Franka: 7 + 2
  // fingers); the arm's are the non-prismatic positions.
  int mimic = 0, prismatic = 0;
  for (int l = 1; l < robot.num_links(); ++l) mimic += robot.link_joint(l).mimic ? 1 : 0;
  for (int i = 0; i < robot.num_positions(); ++i) {
    prismatic += robot.link_joint(robot.position_link(i)).type == JointType::kPrismatic;
  }
  rc.joint_count = robot.num_positions() + mimic;
  rc.arm_joints = robot.num_positions() - prismatic;
  rc.sim = a.sim;
  std::unique_ptr<dds::DdsDomain> domain;
  if (a.loopback) domain = std::make_unique<dds::DdsDomain>(a.domain, dds::loopback_config_xml());
  dds::DdsParticipant participant(a.domain);
  dds::EpisodeRecorder recorder(participant, rc);
  std::printf("record: %s, %zu views %dx%d%s, into %s on DDS domain %u\n", task.task.c_str(),
              rc.views.size(), rc.width, rc.height, rc.labels ? " + labels" : "", a.out.c_str(),
              a.domain);
  std::fflush(stdout);
  const std::string provenance = std::string("gendp record over DDS: task ") + task.task +
                                 ", config " + a.config + ", domain " + std::to_string(a.domain) +
                                 (a.sim ? ", simulated (--sim)" : ", real robot");
  auto write = [&](Episode e) {
    e.provenance = provenance;
    const std::string path = episode_path(a.out, first_free_index(a.out));
    write_episode(path, e);
    std::printf("record: wrote %s (%lld frames)\n", path.c_str(), static_cast<long long>(e.frames));
    std::fflush(stdout);
  };
  auto previous = std::signal(SIGINT, on_record_sigint);
  int written = 0;
  std::int64_t frames_seen = 0;
  double last_frame = now_s();
  while (written < a.episodes && !g_record_stop) {
    recorder.wait(0.05);
    recorder.poll();
    if (recorder.counts().frames != frames_seen) {
      frames_seen = recorder.counts().frames;
      last_frame = now_s();
    }
    while (recorder.has_finished_episode() && written < a.episodes) {
      write(recorder.take_episode());
      ++written;
    }
    if (written < a.episodes && recorder.current_frames() > 0 && now_s() - last_frame > a.idle_s) {
      write(recorder.take_episode(true));
      ++written;
    }
  }
  if (g_record_stop && written < a.episodes && recorder.current_frames() > 0) {
    write(recorder.take_episode(true));
    ++written;
  }
  std::signal(SIGINT, previous);
  std::printf("record finished: %d episode(s); %s\n", written, recorder.counts().report().c_str());
}

}  // namespace

void register_record_command(CLI::App& app) {
  auto args = std::make_shared<RecordArgs>();
  CLI::App* cmd = app.add_subcommand(
      "record", "Record demonstrations over Cyclone DDS into episode files (platform/dds)");
  cmd->add_option("--config", args->config, "task config (views, image size, robot)")->required();
  cmd->add_option("--set", args->overrides, "key=value override of --config");
  cmd->add_option("--out", args->out, "folder of episode_<k>.hdf5 files")->required();
  cmd->add_option("--episodes", args->episodes, "episodes to record, then stop");
  cmd->add_option("--domain", args->domain, "DDS domain id");
  cmd->add_flag("--loopback", args->loopback, "loopback-only DDS (no multicast; one machine)");
  cmd->add_option("--idle", args->idle_s, "seconds without a frame that end an episode");
  cmd->add_flag("--sim", args->sim, "mark the files as simulated (the twin)");
  cmd->callback([args] { run_record(*args); });
}

}  // namespace gendp::tools
