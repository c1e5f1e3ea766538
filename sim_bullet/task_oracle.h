#pragma once
// Either task's privileged-state oracle behind one interface: for an oracle demonstration
// from the episode's start (OracleRollout), or taking the arm over from whatever state a
// policy left it in (PolicyRollout's oracle takeover).
#include <memory>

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
  // where it lies; the grasp mode is the one nearest the TCP's place on the object.
  static TaskOracle take_over(Task& task, double lift_m);

  explicit operator bool() const { return hang || pencil; }
  Action10 next() { return hang ? hang->next_action() : pencil->next_action(); }
  bool finished() const { return hang ? hang->finished() : pencil->finished(); }
  double noise_scale() const { return hang ? hang->noise_scale() : pencil->noise_scale(); }
  const char* phase_name() const { return hang ? hang->phase_name() : pencil->phase_name(); }
};

}  // namespace gendp::sim
