#include "sim_bullet/task_oracle.h"

#include <string>

#include "core/init_error.h"
#include "sim_bullet/task_hang_mug.h"
#include "sim_bullet/task_insert_pencil.h"

namespace gendp::sim {

int TaskOracle::num_grasp_modes(const std::string& task_name) {
  if (task_name == "hang_mug") return HangMugOracle::kNumGraspModes;
  if (task_name == "insert_pencil") return InsertPencilOracle::kNumGraspModes;
  throw InitError("sim::TaskOracle: no oracle for task '" + task_name + "'");
}

void TaskOracle::check_grasp_mode(const std::string& task_name, int mode, const std::string& what) {
  const int modes = num_grasp_modes(task_name);
  if (mode < -1 || mode >= modes) {
    throw InitError(what + " " + std::to_string(mode) + ": " + task_name +
                    "'s oracle has modes 0-" + std::to_string(modes - 1));
  }
}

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

TaskOracle TaskOracle::take_over(Task& task, double lift_m, int mode) {
  check_grasp_mode(task.name(), mode, "sim::TaskOracle: grasp mode");
  const bool held = task.robot().grasp_engaged();
  TaskOracle o;
  if (auto* hang = dynamic_cast<HangMugTask*>(&task)) {
    o.hang = std::make_unique<HangMugOracle>(
        *hang, mode >= 0 ? mode : HangMugOracle::grasp_mode_in_hand(*hang));
    if (held) {
      o.hang->take_over_holding(lift_m);
    } else {
      o.hang->take_over_grasping();
    }
  } else if (auto* pencil = dynamic_cast<InsertPencilTask*>(&task)) {
    o.pencil = std::make_unique<InsertPencilOracle>(
        *pencil, mode >= 0 ? mode : InsertPencilOracle::grasp_mode_in_hand(*pencil));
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
