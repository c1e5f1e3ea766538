#include "support/demo_privileged_state.h"

#include "core/init_error.h"
#include "platform/episode_file.h"
#if GENDP_HAVE_BULLET
#include "sim_bullet/privileged_state.h"
#endif

namespace gendp::tools {

std::vector<float> demo_privileged_state(PrivilegedState state, const std::string& path) {
  if (state == PrivilegedState::kNone) return {};
#if GENDP_HAVE_BULLET
  const std::string provenance = read_episode_provenance(path);
  return sim::privileged_state(state, sim::randomization_of_provenance(provenance, path));
#else
  throw InitError(path + ": privileged state " + privileged_state_name(state) +
                  " needs the twin, and gendp was built without Bullet");
#endif
}

}  // namespace gendp::tools
