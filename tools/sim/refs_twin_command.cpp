// gendp refs twin: the reference descriptors of a twin task for the SIMULATED `twin-parts`
// backbone: per descriptor, the mean noise-free descriptor of one part over the category's
// TRAIN instances (their catalog instance labels), so no test instance's appearance leaks
// into the references. The (S, D) float32 .npy has the layout of the authors' sel_feats.
//   hang_mug:       S = 3: mug handle, mug body, mug rim
//   insert_pencil:  S = 1: pencil tip
#include <CLI/CLI.hpp>

#include <cstdio>

#include "core/init_error.h"
#include "core/reference_descriptors.h"
#include "sim_bullet/object_catalog.h"
#include "sim_bullet/twin_parts_backbone.h"

namespace gendp::tools {

namespace {

struct RefsTwinArgs {
  std::string task, out;
  int dim = 384;
};

void run_refs_twin(const RefsTwinArgs& a) {
  using namespace sim;
  std::vector<PartId> parts;
  Category category;
  if (a.task == "hang_mug") {
    parts = {kPartMugHandle, kPartMugBody, kPartMugRim};
    category = Category::kMug;
  } else if (a.task == "insert_pencil") {
    parts = {kPartPencilTip};
    category = Category::kPencil;
  } else {
    throw InitError("refs twin: unknown task '" + a.task + "' (hang_mug | insert_pencil)");
  }
  const ObjectCatalog catalog;
  std::vector<std::uint16_t> labels;
  for (const auto& id : catalog.ids(category, Split::kTrain)) {
    labels.push_back(catalog.instance_label(id));
  }
  TwinPartsConfig config;
  config.dim = a.dim;
  TwinPartsBackbone backbone(config);
  ReferenceDescriptors d;
  d.count = static_cast<int>(parts.size());
  d.dim = a.dim;
  d.data.resize(static_cast<std::size_t>(d.count) * d.dim);
  for (std::size_t s = 0; s < parts.size(); ++s) {
    const StepStatus st =
        backbone.part_reference(parts[s], labels.data(), static_cast<int>(labels.size()),
                                &d.data[s * static_cast<std::size_t>(d.dim)]);
    if (!st.ok()) throw InitError(std::string("refs twin: ") + st.detail);
  }
  save_reference_descriptors(a.out, d);
  std::printf("wrote %s: (%d, %d) float32 from %zu train instances, backbone '%s'\n", a.out.c_str(),
              d.count, d.dim, labels.size(), backbone.name());
}

}  // namespace

void register_refs_twin_command(CLI::App& app) {
  CLI::App* refs = app.get_subcommand("refs");  // registered before the sim/ commands
  auto* cmd = refs->add_subcommand(
      "twin", "References of a twin task for the simulated twin-parts backbone (train instances)");
  auto a = std::make_shared<RefsTwinArgs>();
  cmd->add_option("--task", a->task, "hang_mug or insert_pencil")->required();
  cmd->add_option("--out", a->out, "output .npy")->required();
  cmd->add_option("--dim", a->dim, "D of the twin-parts backbone")->capture_default_str();
  cmd->callback([a] { run_refs_twin(*a); });
}

}  // namespace gendp::tools
