#include "sim_bullet/demo_provenance.h"

#include "sim_bullet/twin_revision.h"

namespace gendp::sim {

std::string yaw_range_provenance(const std::string& task, const TaskConfig& config) {
  const YawRange r = make_task(task, config)->yaw_range();
  return r.full_circle() ? "" : "; object yaw in " + r.text();
}

bool provenance_names_a_yaw_window(const std::string& provenance) {
  return provenance.find("; object yaw in [") != std::string::npos;
}

std::string demo_provenance(const std::string& task, const TaskConfig& config, std::uint64_t seed,
                            const std::string& how, const std::string& camera_rig) {
  return "twin demonstration: task " + task + ", split " + config.split + ", fixture " +
         config.fixture + ", seed " + std::to_string(seed) + yaw_range_provenance(task, config) +
         "; " + how + (camera_rig == "front" ? "" : "; camera rig " + camera_rig) +
         "; twin revision " + std::to_string(kTwinRevision) +
         (config.grasp_assist_aligns ? "" : " without aligning pads") + ", oracle revision " +
         std::to_string(kOracleRevision);
}

}  // namespace gendp::sim
