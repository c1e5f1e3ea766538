#include "sim_bullet/task_oracle.h"

#include <string>

#include "core/init_error.h"
#include "sim_bullet/task_hang_mug.h"
#include "sim_bullet/task_insert_pencil.h"

namespace gendp::sim {

TaskOracle TaskOracle::start(Task& task, int mode) {
  TaskOracle o;
  if (auto* hang = dynamic_cast<HangMugTask*>(&task)) {
    o.hang = std::make_unique<HangMugOracle>(*hang, mode);
  } else if (auto* pencil = dynamic_cast<InsertPencilTask*>(&task)) {
    o.pencil = std::make_unique<InsertPencilOracle>(*pencil, mode);
  } else {
    throw InitError(std::string("sim::TaskOracle: no oracle for task '") + task.name() + "'");
  }
  return o;
}

TaskOracle TaskOracle::take_over(Task& task, double lift_m) {
  const bool held = task.robot().grasp_engaged();
  TaskOracle o;
  if (auto* hang = dynamic_cast<HangMugTask*>(&task)) {
    o.hang = std::make_unique<HangMugOracle>(*hang, HangMugOracle::grasp_mode_in_hand(*hang));
    if (held) {
      o.hang->take_over_holding(lift_m);
    } else {
      o.hang->take_over_grasping();
    }
  } else if (auto* pencil = dynamic_cast<InsertPencilTask*>(&task)) {
    o.pencil = std::make_unique<InsertPencilOracle>(
        *pencil, InsertPencilOracle::grasp_mode_in_hand(*pencil));
    if (held) {
      o.pencil->take_over_holding(lift_m);
    } else {
      o.pencil->take_over_grasping();
    }
  } else {
    throw InitError(std::string("sim::TaskOracle: no oracle for task '") + task.name() + "'");
  }
  return o;
}

}  // namespace gendp::sim
