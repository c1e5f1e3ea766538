#pragma once
// Per-step episode trace, the same for oracle and policy rollouts so that their runs on the
// same seeds compare row by row: after each policy step, the TCP xyz, the gripper width, the
// manipulated object's xyz (the task's first object), whether the task's criterion holds, then
// the object's and the TCP's world orientation (how a held mug is turned decides whether it
// hangs; positions alone could not show it).
#include <array>
#include <span>
#include <string>

#include "sim_bullet/task.h"

namespace gendp::sim {

// tcp_x, tcp_y, tcp_z, gripper_width, object_x, object_y, object_z, success (0 / 1),
// object_qx, object_qy, object_qz, object_qw, tcp_qx, tcp_qy, tcp_qz, tcp_qw (unit quaternions,
// w >= 0). The orientation columns come last so that the first eight keep their indices.
using TraceRow = std::array<float, 16>;

// The row of the task's current state.
TraceRow trace_row(Task& task);

// CSV with a header, one numbered row per step (1-based); InitError naming the path when it
// cannot be written.
void write_trace_csv(const std::string& path, std::span<const TraceRow> rows);

}  // namespace gendp::sim
