#include "sim_bullet/demo_provenance.h"

#include "sim_bullet/twin_revision.h"

namespace gendp::sim {

std::string demo_provenance(const std::string& task, const TaskConfig& config, std::uint64_t seed,
                            const std::string& how, const std::string& camera_rig) {
  return "twin demonstration: task " + task + ", split " + config.split + ", fixture " +
         config.fixture + ", seed " + std::to_string(seed) + "; " + how +
         (camera_rig == "front" ? "" : "; camera rig " + camera_rig) + "; twin revision " +
         std::to_string(kTwinRevision) +
         (config.grasp_assist_aligns ? "" : " without aligning pads") + ", oracle revision " +
         std::to_string(kOracleRevision);
}

}  // namespace gendp::sim
