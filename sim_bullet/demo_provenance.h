#pragma once
// What a twin demonstration records about how it was made (Episode::provenance, written as the
// episode file's `gendp_provenance`): the task, instance split, fixture, seed, what drove the
// arm, and the twin's and the oracles' revisions (sim_bullet/twin_revision.h), so that
// demonstrations from different twins or oracles can be told apart once they share a folder
// (`gendp info --episodes DIR`).
#include <cstdint>
#include <string>

#include "sim_bullet/task.h"

namespace gendp::sim {

// "twin demonstration: task T, split S, fixture F, seed N; <how>; twin revision R, oracle
// revision O". `how` says what drove the arm (e.g. "oracle grasp mode 1"); "twin revision R
// without aligning pads" when TaskConfig::grasp_assist_aligns was turned off; "; camera rig NAME"
// after `how` for a rig other than the default "front" (sim_bullet/camera_rig.h; read back by
// tools/support/demo_camera_rig.h).
std::string demo_provenance(const std::string& task, const TaskConfig& config, std::uint64_t seed,
                            const std::string& how, const std::string& camera_rig = "front");

}  // namespace gendp::sim
