#pragma once
// The one interface through which the semantic field gets per-view features: an image in,
// an (h, w, D) feature grid out. Implementations: DINOv2 (core/dinov2_*), the twin's
// rendered part descriptors (sim_bullet/, simulated), and small test backbones.
//
// Lifetime contract (the runtime's static-memory rule): everything a backbone needs is
// sized and allocated in its constructor / init from its config; compute() allocates
// nothing, throws nothing and reports bad input through StepStatus.
#include "core/image_view.h"
#include "core/step_status.h"

namespace gendp {

// What one view hands the backbone. part_labels is present only in the twin (rendered per
// pixel) and is what the simulated `twin-parts` backbone reads; real backbones ignore it.
struct BackboneInput {
  ColorImageView color;
  LabelImageView part_labels;
  LabelImageView instance_labels;
  int view_index = 0;
};

struct BackboneShape {
  int image_h = 0, image_w = 0;  // the view size compute() accepts
  int grid_h = 0, grid_w = 0;    // output patch grid; spec §2 default (H/10, W/10)
  int dim = 0;                   // D
};

// Default patch grid for an H x W view: (H/10, W/10), i.e. 24 x 32 for 240 x 320 (spec §2).
inline BackboneShape default_backbone_shape(int image_h, int image_w, int dim) {
  return {image_h, image_w, image_h / 10, image_w / 10, dim};
}

class FeatureBackbone {
 public:
  virtual ~FeatureBackbone() = default;
  // Short name that labels every result made with it, e.g. "dinov2-vits14",
  // "twin-parts (simulated)".
  virtual const char* name() const = 0;
  virtual BackboneShape shape() const = 0;
  // Writes shape().grid_h x grid_w x dim floats to out. No allocation.
  virtual StepStatus compute(const BackboneInput& in, FeatureGridSpan out) = 0;
};

}  // namespace gendp
