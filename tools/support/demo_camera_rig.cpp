#include "support/demo_camera_rig.h"

#include "core/init_error.h"
#include "platform/episode_file.h"

namespace gendp::tools {

std::string camera_rig_of_provenance(const std::string& provenance) {
  if (provenance.rfind("twin demonstration", 0) != 0) return "";
  const std::string tag = "; camera rig ";
  const std::size_t at = provenance.find(tag);
  if (at == std::string::npos) return "front";
  const std::size_t from = at + tag.size();
  const std::size_t to = provenance.find_first_of(";,", from);
  return provenance.substr(from, to == std::string::npos ? std::string::npos : to - from);
}

std::string demonstrations_camera_rig(const std::vector<std::string>& files) {
  std::string rig, first;
  for (const std::string& f : files) {
    const std::string r = camera_rig_of_provenance(read_episode_provenance(f));
    if (r.empty()) continue;
    if (rig.empty()) {
      rig = r;
      first = f;
    } else if (r != rig) {
      throw InitError("demonstrations from two camera rigs: '" + first + "' (" + rig + ") and '" +
                      f + "' (" + r + ")");
    }
  }
  return rig;
}

std::string resolve_camera_rig(const std::string& requested, const std::string& recorded,
                               const std::string& policy_path) {
  if (!requested.empty() && !recorded.empty() && requested != recorded) {
    throw InitError("--camera-rig " + requested + ": policy '" + policy_path +
                    "' was trained on demonstrations from camera rig " + recorded);
  }
  if (!requested.empty()) return requested;
  return recorded.empty() ? "front" : recorded;
}

}  // namespace gendp::tools
