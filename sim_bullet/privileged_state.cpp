#include "sim_bullet/privileged_state.h"

#include <cmath>
#include <cstdlib>

#include "core/init_error.h"
#include "sim_bullet/demo_provenance.h"

namespace gendp::sim {
namespace {

// The text after "<key> " up to the next ',' or ';' ("" when the key is absent).
std::string field_of(const std::string& text, const std::string& key) {
  const std::string tag = key + " ";
  std::size_t at = text.find(" " + tag);
  if (at == std::string::npos) return "";
  at += 1 + tag.size();
  const std::size_t to = text.find_first_of(",;", at);
  return text.substr(at, to == std::string::npos ? std::string::npos : to - at);
}

}  // namespace

std::vector<float> privileged_state(PrivilegedState state, const TaskRandomization& r) {
  if (state == PrivilegedState::kObjectYaw) {
    return {static_cast<float>(std::cos(r.object_yaw)), static_cast<float>(std::sin(r.object_yaw))};
  }
  return {};
}

TaskRandomization randomization_of_provenance(const std::string& provenance,
                                              const std::string& what) {
  const std::string head = "twin demonstration:";
  const std::string task = field_of(provenance, "task"), seed = field_of(provenance, "seed");
  TaskConfig config;
  config.split = field_of(provenance, "split");
  config.fixture = field_of(provenance, "fixture");
  config.object_yaw = provenance_names_a_yaw_window(provenance) ? "default" : "full";
  char* end = nullptr;
  const unsigned long long s = seed.empty() ? 0 : std::strtoull(seed.c_str(), &end, 10);
  if (provenance.rfind(head, 0) != 0 || task.empty() || config.split.empty() ||
      config.fixture.empty() || seed.empty() || end == nullptr || *end != '\0') {
    throw InitError(what + ": gendp_provenance '" + provenance.substr(0, 120) +
                    "' is not a twin demonstration's (task, split, fixture, seed): the twin "
                    "state it was recorded in cannot be recovered");
  }
  try {
    config.validate();
    auto t = make_task(task, config);
    t->reset(static_cast<std::uint64_t>(s));
    return t->randomization();
  } catch (const InitError& e) {
    throw InitError(what + ": provenance: " + e.what());
  }
}

}  // namespace gendp::sim
