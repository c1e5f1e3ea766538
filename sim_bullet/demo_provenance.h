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

// "twin demonstration: task T, split S, fixture F, seed N[; object yaw in [A, B) deg]; <how>;
// twin revision R, oracle revision O". The yaw clause is there when the reset drew the yaw from
// less than the full circle (Task::yaw_range: Hang Mug's default window); files without it drew
// from [-pi, pi) (every file written before 2026-12-24, and TaskConfig::object_yaw "full"). `how`
// says what drove the arm (e.g. "oracle grasp mode 1"); "twin revision R without aligning pads"
// when TaskConfig::grasp_assist_aligns was turned off; "; camera rig NAME" after `how` for a rig
// other than the default "front" (sim_bullet/camera_rig.h; read back by
// tools/support/demo_camera_rig.h).
std::string demo_provenance(const std::string& task, const TaskConfig& config, std::uint64_t seed,
                            const std::string& how, const std::string& camera_rig = "front");

// The yaw clause above ("" for a full-circle draw), and whether a provenance has one (then the
// demonstration was made with TaskConfig::object_yaw "default", else "full").
std::string yaw_range_provenance(const std::string& task, const TaskConfig& config);
bool provenance_names_a_yaw_window(const std::string& provenance);

}  // namespace gendp::sim
