#pragma once
// The `backbone:` section of a config file:
//
//   backbone:
//     kind: dinov2            # dinov2 | twin-parts | color-pool
//     model: small            # dinov2: small | base | large | giant (ViT-S/B/L/G 14)
//     registers: false        # dinov2: the -with-registers checkpoints (4 register tokens)
//     weights: models/facebook/dinov2-small/model.safetensors   # dinov2; default as shown
//     threads: 2              # executor threads for the backbone (>= 1)
//     pos_interpolation: bicubic   # dinov2, optional: bicubic | bicubic-antialias |
//                                  # bicubic-offset (default: what the HF model class does)
//     round_to_u8: true       # dinov2, optional: round the resized image to uint8 (PIL)
//
// Errors are InitErrors naming the source and the key ("cfg.yaml: backbone.model: expected
// one of small, base, large, giant, got 'huge'"); unknown keys are errors too. For kinds
// other than dinov2 only `kind` and `threads` are read here; their owners read the rest of
// `section`.
#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>

#include "core/dinov2_config.h"

namespace gendp {

struct BackboneSelection {
  std::string kind;  // "dinov2", "twin-parts", "color-pool"
  int threads = 1;
  std::optional<Dinov2Config> dinov2;  // set for kind dinov2 (validated)
  YAML::Node section;                  // the whole section, for other kinds' owners
};

// `backbone` is the section's node; `source` names the file in messages.
BackboneSelection parse_backbone_config(const YAML::Node& backbone, const std::string& source);

// Loads `path` and parses its top-level `backbone:` section.
BackboneSelection load_backbone_config(const std::string& path);

}  // namespace gendp
