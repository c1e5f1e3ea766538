#pragma once
// Builds the feature backbone a config's `backbone:` section names, sized for the field
// config's views and grid, with its executor. Shared by train, eval, refs and deploy so a
// policy is always evaluated with the backbone it was trained with.
#include <memory>
#include <string>

#include "core/executor.h"
#include "core/feature_backbone.h"
#include "core/semantic_field_config.h"
#include "platform/backbone_config_yaml.h"

namespace gendp::tools {

struct BackboneInstance {
  std::unique_ptr<Executor> executor;
  std::unique_ptr<FeatureBackbone> backbone;
  // Everything that changes the backbone's output (cache keys, result labels).
  std::string key;

  // The backbone as one owning object (it keeps its executor alive).
  std::unique_ptr<FeatureBackbone> backbone_owner() &&;
};

// InitError naming the source and key on a bad section or a mismatch with the field config
// (feature_dim vs the backbone's D, grid, image size).
BackboneInstance make_backbone(const BackboneSelection& selection, const SemanticFieldConfig& field,
                               const std::string& source);

}  // namespace gendp::tools
