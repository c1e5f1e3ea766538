// gendp replay --policy FILE --data DIR [--episodes K] [--stride S]
// The open-loop check: the policy's action chunks on recorded demonstrations against the
// actions the demonstrator took. Each frame's field is built by the runtime's observation
// pipeline from the episode file (as training's precompute does), the policy samples a chunk
// from frames (t-1, t), and each executed row t+k is compared with the recorded action t+k.
// A policy that fails closed loop with small errors here points at the rollout; one with
// large errors at the training. Prints per-row position / rotation / gripper errors;
// --csv FILE also writes every compared row (where along an episode do they disagree?).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "core/init_error.h"
#include "core/observation_pipeline.h"
#include "core/rotation_repr.h"
#include "platform/episode_file.h"
#include "platform/episode_observation.h"
#include "platform/thread_pool.h"
#include "support/demo_privileged_state.h"
#include "support/policy_bundle.h"

namespace gendp::tools {
namespace {

struct ReplayArgs {
  std::string policy, data, csv;
  int episodes = 3, stride = 8, threads = 0;
  std::uint64_t seed = 0;
};

struct RowError {
  double pos_mm = 0, rot_deg = 0, grip = 0;
  int n = 0;
};

void run_replay(const ReplayArgs& a) {
  if (a.episodes < 1 || a.stride < 1) throw InitError("--episodes and --stride must be >= 1");
  PolicyBundle bundle = load_policy_bundle(a.policy, a.threads);
  const TaskConfig& tc = bundle.task;
  const PolicyConfig& pc = tc.policy;
  const SemanticFieldConfig& fc = tc.field.pipeline.field;
  if (pc.arms != 1) throw InitError("replay: only 1-arm policies");
  BackboneInstance backbone;
  if (tc.backbone) backbone = tc.make_backbone();
  ThreadPool pool(pc.threads);
  PolicyData data(*bundle.model);
  auto robot = std::make_shared<const RobotModel>(RobotModel::from_urdf_file(tc.field.robot.urdf));
  const int n_obs = pc.n_obs_steps, n_act = pc.n_action_steps;
  const std::size_t field_size =
      static_cast<std::size_t>(fc.output_channels()) * static_cast<std::size_t>(fc.num_points);
  std::vector<RowError> rows(static_cast<std::size_t>(n_act));
  std::vector<float> conds;  // the global condition of every sampled chunk
  std::ofstream csv;
  if (!a.csv.empty()) {
    csv.open(a.csv);
    if (!csv) throw InitError("replay: cannot write '" + a.csv + "'");
    csv << "episode,frame,row,pos_mm,rot_deg,gripper_err,x,y,z,demo_x,demo_y,demo_z,"
           "roll_deg,pitch_deg,yaw_deg,demo_roll_deg,demo_pitch_deg,demo_yaw_deg\n";
  }
  const auto files = list_episode_files(a.data);
  const int n_ep = std::min<int>(a.episodes, static_cast<int>(files.size()));
  std::printf("replay %s on %d episode(s) of %s (backbone %s), chunks every %d frames\n",
              a.policy.c_str(), n_ep, a.data.c_str(), tc.backbone_label().c_str(), a.stride);
  for (int e = 0; e < n_ep; ++e) {
    const Episode ep = read_episode(files[static_cast<std::size_t>(e)], fc.views);
    EpisodeObservation obs(ep, fc, robot, files[static_cast<std::size_t>(e)]);
    ObservationPipeline pipe(tc.field.pipeline, obs.robots(), backbone.backbone.get(), tc.refs);
    std::vector<float> fields(static_cast<std::size_t>(ep.frames) * field_size);
    for (std::int64_t t = 0; t < ep.frames; ++t) {
      obs.load_frame(t);
      const StepStatus s = pipe.step(obs.views(), obs.joint_positions());
      if (!s.ok()) {
        throw InitError(files[static_cast<std::size_t>(e)] + " frame " + std::to_string(t) + ": " +
                        step_code_name(s.code) + " (" + s.detail + ")");
      }
      std::copy(pipe.output().begin(), pipe.output().end(),
                fields.begin() + static_cast<std::ptrdiff_t>(t * field_size));
    }
    const std::vector<float> privileged =
        demo_privileged_state(pc.privileged, files[static_cast<std::size_t>(e)]);
    RowError ep_err;
    for (std::int64_t t = 0; t < ep.frames; t += a.stride) {
      std::vector<const float*> frames(static_cast<std::size_t>(n_obs));
      for (int j = 0; j < n_obs; ++j) {
        const std::int64_t f = std::max<std::int64_t>(t - (n_obs - 1 - j), 0);
        frames[static_cast<std::size_t>(j)] = fields.data() + f * field_size;
      }
      data.encode(frames, pool, privileged);
      const auto g = data.global_cond();
      conds.insert(conds.end(), g.begin(), g.end());
      const StepStatus s = policy_sample(*bundle.model, data, data.global_cond().data(),
                                         a.seed * 1009 + static_cast<std::uint64_t>(t), pool);
      if (!s.ok()) throw InitError(std::string("policy: ") + step_code_name(s.code));
      const auto exec = data.execute_decoded();
      for (int k = 0; k < n_act; ++k) {
        const std::int64_t f = std::min<std::int64_t>(t + k, ep.frames - 1);
        const double* c = &ep.cartesian_action[static_cast<std::size_t>(f) * 7];
        const ArmAction& p = exec[static_cast<std::size_t>(k)];
        const double dp = std::sqrt(std::pow(p.xyz[0] - c[0], 2) + std::pow(p.xyz[1] - c[1], 2) +
                                    std::pow(p.xyz[2] - c[2], 2));
        Eigen::Matrix3d rp;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) rp(i, j) = p.rotation[3 * i + j];
        const Eigen::Matrix3d rc = euler_xyz_to_matrix(Eigen::Vector3d(c[3], c[4], c[5]));
        const double cosang = std::clamp(((rp.transpose() * rc).trace() - 1) / 2, -1.0, 1.0);
        RowError& r = rows[static_cast<std::size_t>(k)];
        const double deg = std::acos(cosang) * 180 / M_PI, grip = std::abs(p.gripper - c[6]);
        r.pos_mm += 1000 * dp;
        r.rot_deg += deg;
        r.grip += grip;
        ++r.n;
        ep_err.pos_mm += 1000 * dp;
        ep_err.rot_deg += deg;
        ep_err.grip += grip;
        ++ep_err.n;
        if (csv.is_open()) {
          const Eigen::Vector3d eul = matrix_to_euler_xyz(rp) * (180 / M_PI);
          char line[512];
          std::snprintf(line, sizeof line,
                        "%d,%lld,%d,%.2f,%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.2f,%.2f,%.2f,"
                        "%.2f,%.2f,%.2f\n",
                        e, static_cast<long long>(t), k, 1000 * dp, deg, grip, p.xyz[0], p.xyz[1],
                        p.xyz[2], c[0], c[1], c[2], eul[0], eul[1], eul[2], c[3] * 180 / M_PI,
                        c[4] * 180 / M_PI, c[5] * 180 / M_PI);
          csv << line;
        }
      }
    }
    std::printf("  %s: %lld frames, mean error %.1f mm, %.2f deg, gripper %.4f\n",
                files[static_cast<std::size_t>(e)].c_str(), static_cast<long long>(ep.frames),
                ep_err.pos_mm / ep_err.n, ep_err.rot_deg / ep_err.n, ep_err.grip / ep_err.n);
    std::fflush(stdout);
  }
  // How much the encoder's output moves between observations: a policy whose condition
  // hardly varies cannot follow the scene (the failure xyz_scale fixed, policy_config.h).
  const std::size_t dim = static_cast<std::size_t>(pc.global_cond_dim()), n = conds.size() / dim;
  std::vector<double> mean(dim, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t d = 0; d < dim; ++d) mean[d] += conds[i * dim + d] / static_cast<double>(n);
  double spread = 0, norm = 0;
  for (std::size_t d = 0; d < dim; ++d) norm += mean[d] * mean[d];
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t d = 0; d < dim; ++d) spread += std::pow(conds[i * dim + d] - mean[d], 2);
  std::printf("global condition: rms deviation from its mean / |mean| = %.4f over %zu chunks\n",
              std::sqrt(spread / static_cast<double>(n)) / std::sqrt(norm), n);
  std::printf("executed row | position mm | rotation deg | gripper\n");
  for (int k = 0; k < n_act; ++k) {
    const RowError& r = rows[static_cast<std::size_t>(k)];
    std::printf("  t+%d        | %8.2f    | %8.3f     | %.4f\n", k, r.pos_mm / r.n, r.rot_deg / r.n,
                r.grip / r.n);
  }
}

}  // namespace

void register_replay_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "replay",
      "Open-loop check: the policy's action chunks on recorded demonstrations vs the actions "
      "taken (position / rotation / gripper error per executed row)");
  auto a = std::make_shared<ReplayArgs>();
  cmd->add_option("--policy", a->policy, "trained policy file (safetensors)")->required();
  cmd->add_option("--data", a->data, "folder of episode_<k>.hdf5 files")->required();
  cmd->add_option("--episodes", a->episodes, "first K episodes by index")->capture_default_str();
  cmd->add_option("--stride", a->stride, "frames between sampled chunks")->capture_default_str();
  cmd->add_option("--threads", a->threads, "policy threads (0 = the file's config)");
  cmd->add_option("--seed", a->seed, "sampling seed")->capture_default_str();
  cmd->add_option("--csv", a->csv,
                  "also write every compared row (episode, frame, row, errors, policy and "
                  "demonstrated xyz and Euler angles) to this CSV file");
  cmd->callback([a] { run_replay(*a); });
}

}  // namespace gendp::tools
