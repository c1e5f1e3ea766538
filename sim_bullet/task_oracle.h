#pragma once
// Either task's privileged-state oracle behind one interface: for an oracle demonstration
// from the episode's start (OracleRollout), or taking the arm over from whatever state a
// policy left it in (PolicyRollout's oracle takeover).
#include <memory>
#include <string>

#include "sim_bullet/oracle_hang_mug.h"
#include "sim_bullet/oracle_insert_pencil.h"
#include "sim_bullet/task.h"

namespace gendp::sim {

struct TaskOracle {
  std::unique_ptr<HangMugOracle> hang;
  std::unique_ptr<InsertPencilOracle> pencil;

  // From the episode's start, grasp mode `mode`; InitError for an unknown task.
  static TaskOracle start(Task& task, int mode);
  // From the current state: with the object in the hand (the robot's grasp engaged) it is
  // measured there and carried on (first lifted lift_m if lift_m > 0), otherwise grasped afresh
  // where it lies. The grasp mode is `mode` if >= 0 (the one the demonstrations were made with,
  // e.g. gendp collect --grasp-mode 0: a fresh grasp is then that mode's, and a held object is
  // hung or inserted at that mode's place), else the one nearest the TCP's place on the object.
  // InitError for an unknown task or a mode its oracle lacks.
  static TaskOracle take_over(Task& task, double lift_m, int mode = -1);

  // How many grasp modes the named task's oracle has (hang_mug 3, insert_pencil 3); InitError
  // for an unknown task. Modes -1 (drawn / read off the hand) .. this - 1 are valid.
  static int num_grasp_modes(const std::string& task_name);
  // InitError unless mode is in -1 .. num_grasp_modes(task_name) - 1; `what` starts the message.
  static void check_grasp_mode(const std::string& task_name, int mode, const std::string& what);

  explicit operator bool() const { return hang || pencil; }
  Action10 next() { return hang ? hang->next_action() : pencil->next_action(); }
  bool finished() const { return hang ? hang->finished() : pencil->finished(); }
  double noise_scale() const { return hang ? hang->noise_scale() : pencil->noise_scale(); }
  const char* phase_name() const { return hang ? hang->phase_name() : pencil->phase_name(); }
};

}  // namespace gendp::sim
