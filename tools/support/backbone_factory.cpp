#include "support/backbone_factory.h"

#include <sstream>

#include "core/color_backbone.h"
#include "core/dinov2_backbone.h"
#include "core/init_error.h"
#include "platform/thread_pool.h"
#include "platform/yaml_fields.h"
#if GENDP_HAVE_BULLET
#include "sim_bullet/twin_parts_backbone.h"
#endif

namespace gendp::tools {

namespace {

class OwningBackbone final : public FeatureBackbone {
 public:
  explicit OwningBackbone(BackboneInstance b) : b_(std::move(b)) {}
  const char* name() const override { return b_.backbone->name(); }
  BackboneShape shape() const override { return b_.backbone->shape(); }
  StepStatus compute(const BackboneInput& in, FeatureGridSpan out) override {
    return b_.backbone->compute(in, out);
  }

 private:
  BackboneInstance b_;
};

}  // namespace

std::unique_ptr<FeatureBackbone> BackboneInstance::backbone_owner() && {
  if (!backbone) return nullptr;
  return std::make_unique<OwningBackbone>(std::move(*this));
}

BackboneInstance make_backbone(const BackboneSelection& sel, const SemanticFieldConfig& field,
                               const std::string& source) {
  BackboneInstance out;
  out.executor = std::make_unique<ThreadPool>(sel.threads);
  const BackboneShape view{field.image_height, field.image_width, field.grid_h, field.grid_w,
                           field.feature_dim};
  std::ostringstream key;
  if (sel.kind == "dinov2") {
    out.backbone = std::make_unique<Dinov2Backbone>(*sel.dinov2, view, *out.executor);
    key << "dinov2;" << out.backbone->name() << ";" << sel.dinov2->weights_path();
  } else if (sel.kind == "color-pool") {
    out.backbone = std::make_unique<ColorPoolBackbone>(view);
    key << "color-pool";
  } else if (sel.kind == "twin-parts") {
#if GENDP_HAVE_BULLET
    sim::TwinPartsConfig c;
    const YamlSection s(sel.section, source, "backbone");
    s.allow_only({"kind", "threads", "dim", "embedding_seed", "w_category", "w_part", "w_instance",
                  "w_noise"});
    c.image_h = field.image_height;
    c.image_w = field.image_width;
    c.grid_h = field.grid_h;
    c.grid_w = field.grid_w;
    c.dim = field.feature_dim;
    s.get("dim", c.dim);
    s.get("embedding_seed", c.embedding_seed);
    s.get("w_category", c.w_category);
    s.get("w_part", c.w_part);
    s.get("w_instance", c.w_instance);
    s.get("w_noise", c.w_noise);
    out.backbone = std::make_unique<sim::TwinPartsBackbone>(c);
    key << "twin-parts;D=" << c.dim << ";seed=" << c.embedding_seed << ";w=" << c.w_category << ","
        << c.w_part << "," << c.w_instance << "," << c.w_noise;
#else
    throw InitError(source + ": backbone.kind: twin-parts needs the twin (built without Bullet)");
#endif
  } else {
    throw InitError(source + ": backbone.kind: unknown '" + sel.kind + "'");
  }
  const BackboneShape got = out.backbone->shape();
  if (got.dim != field.feature_dim || got.grid_h != field.grid_h || got.grid_w != field.grid_w ||
      got.image_h != field.image_height || got.image_w != field.image_width) {
    throw InitError(source + ": backbone '" + std::string(out.backbone->name()) + "' gives " +
                    std::to_string(got.grid_h) + "x" + std::to_string(got.grid_w) + "x" +
                    std::to_string(got.dim) + " features for " + std::to_string(got.image_h) + "x" +
                    std::to_string(got.image_w) + " images; field: expects " +
                    std::to_string(field.grid_h) + "x" + std::to_string(field.grid_w) + "x" +
                    std::to_string(field.feature_dim) + " (field.feature_dim / field.grid)");
  }
  out.key = key.str();
  return out;
}

}  // namespace gendp::tools
