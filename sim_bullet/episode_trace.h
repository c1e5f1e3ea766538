#pragma once
// Per-step episode trace, the same for oracle and policy rollouts so that their runs on the
// same seeds compare row by row: after each policy step, the TCP xyz, the gripper width, the
// manipulated object's xyz (the task's first object) and whether the task's criterion holds.
#include <array>
#include <span>
#include <string>

#include "sim_bullet/task.h"

namespace gendp::sim {

// tcp_x, tcp_y, tcp_z, gripper_width, object_x, object_y, object_z, success (0 / 1).
using TraceRow = std::array<float, 8>;

// The row of the task's current state.
TraceRow trace_row(Task& task);

// CSV with a header, one numbered row per step (1-based); InitError naming the path when it
// cannot be written.
void write_trace_csv(const std::string& path, std::span<const TraceRow> rows);

}  // namespace gendp::sim
