#pragma once
// Which of the twin's camera rigs (sim_bullet/camera_rig.h: camera_rig_preset) a set of
// demonstrations was rendered with, read from their provenance (`gendp_provenance`: twin
// demonstrations made with another rig than the default say "; camera rig NAME"). `gendp
// train` records it in the policy file ("gendp.camera_rig") and `gendp eval` renders with it,
// so a policy is never evaluated with cameras other than those it learned from.
#include <string>
#include <vector>

namespace gendp::tools {

inline constexpr const char* kCameraRigMetadataKey = "gendp.camera_rig";

// "" for a provenance that is not a twin demonstration's (empty, or real-robot recordings),
// else the rig it names, "front" (the default) when it names none.
std::string camera_rig_of_provenance(const std::string& provenance);

// The rig shared by the episode files (each file's root `gendp_provenance`); "" when none is
// a twin demonstration. InitError naming two files and their rigs when they differ.
std::string demonstrations_camera_rig(const std::vector<std::string>& files);

// The rig an evaluation renders with: `requested` ("" = not given) or else the policy's
// recorded one (`recorded`, "" = not recorded: "front"). InitError naming the policy file when
// both are given and differ.
std::string resolve_camera_rig(const std::string& requested, const std::string& recorded,
                               const std::string& policy_path);

}  // namespace gendp::tools
