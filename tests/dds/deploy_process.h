#pragma once
// Shared by the tests that run `gendp deploy` as its own process against a twin node here: a
// random-weight policy of configs/insert_pencil.yaml's sizes whose task config travels in the
// weight file (the bundle loader's path), with actions near a reachable TCP pose pointing down
// so every chunk passes the arm's checks; and the forked deploy process, killed and reaped
// when the test ends however it ends (no orphan).
#if defined(GENDP_DDS_TESTS_TWIN) && defined(GENDP_BIN)
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/policy_weights.h"
#include "support/task_config.h"
#include "tests/support/policy_test_data.h"
#include "tests/support/robot_test_assets.h"

namespace gendp::dds::test {

// configs/insert_pencil.yaml with the checkout's absolute paths.
inline tools::TaskConfig insert_pencil_task() {
  const std::string root = ::gendp::test::repo_root();
  return tools::load_task_config(root + "/configs/insert_pencil.yaml",
                                 {"robot.urdf=" + root + "/assets/robots/panda/panda.urdf",
                                  "refs=" + root + "/configs/refs/insert_pencil_twin_parts.npy"});
}

// (x, y, z, rotation columns 0 and 1, gripper) near a reachable TCP pose pointing down.
inline MinMaxNormalizer reachable_actions() {
  const std::vector<float> lo = {0.40f,  -0.05f, 0.25f, 0.99f,  -0.01f,
                                 -0.01f, -0.01f, -1.0f, -0.01f, 0.01f};
  const std::vector<float> hi = {0.45f, 0.05f, 0.30f,  1.0f,  0.01f,
                                 0.01f, 0.01f, -0.99f, 0.01f, 0.03f};
  return MinMaxNormalizer(lo, hi);
}

// Writes the random-weight policy (policy.threads = 1) into `dir` (emptied first).
inline std::string write_reachable_policy(const std::filesystem::path& dir, std::uint64_t seed) {
  const tools::TaskConfig task = insert_pencil_task();
  PolicyConfig pc = task.policy;
  pc.threads = 1;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string weights = (dir / "policy.safetensors").string();
  write_policy_weights(weights, pc, reachable_actions(),
                       ::gendp::test::random_policy_tensors(pc, seed), task.policy_metadata());
  return weights;
}

// `gendp deploy --policy weights --domain D --loopback --threads 1 --wait 60 <extra>`, run from
// the checkout (relative paths of the stored config resolve there), output into `log`. Fork
// it before this process starts any DDS thread: the child only execs.
class DeployProcess {
 public:
  DeployProcess(const std::string& weights, std::uint32_t domain, const std::string& log,
                const std::vector<std::string>& extra) {
    args_ = {GENDP_BIN,    "deploy",    "--policy", weights,  "--domain", std::to_string(domain),
             "--loopback", "--threads", "1",        "--wait", "60"};
    args_.insert(args_.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (std::string& a : args_) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string root = ::gendp::test::repo_root();
    const int log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (log_fd < 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      if (chdir(root.c_str()) != 0 || dup2(log_fd, STDOUT_FILENO) < 0 ||
          dup2(log_fd, STDERR_FILENO) < 0)
        _exit(126);
      execv(GENDP_BIN, argv.data());
      _exit(127);
    }
    close(log_fd);
  }
  ~DeployProcess() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  DeployProcess(const DeployProcess&) = delete;
  DeployProcess& operator=(const DeployProcess&) = delete;

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  // Waits for the process to end; its wait status.
  int wait() {
    int status = 0;
    waitpid(pid_, &status, 0);
    reaped_ = true;
    return status;
  }

 private:
  std::vector<std::string> args_;
  pid_t pid_ = -1;
  bool reaped_ = false;
};

}  // namespace gendp::dds::test
#endif
