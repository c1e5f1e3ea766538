#pragma once
// The twin state a privileged policy is conditioned on (core/policy_config.h,
// PrivilegedState; a diagnostic that a robot cannot run). It comes from what the task's reset
// drew: in closed loop from the rollout's own reset, and for a recorded demonstration from its
// provenance (sim_bullet/demo_provenance.h: task, split, fixture, seed), by resetting the
// same task with the same seed, which draws the same scene (sim_bullet/task.h).
#include <string>
#include <vector>

#include "core/policy_config.h"
#include "sim_bullet/task.h"

namespace gendp::sim {

// privileged_dim() floats; kObjectYaw: (cos, sin) of the object's yaw at reset.
std::vector<float> privileged_state(PrivilegedState state, const TaskRandomization& r);

// What the reset of the demonstration's episode drew. InitError naming `what` (the file) when
// the provenance is not a twin demonstration's "task T, split S, fixture F, seed N" or names
// an unknown task or instance split.
TaskRandomization randomization_of_provenance(const std::string& provenance,
                                              const std::string& what);

}  // namespace gendp::sim
