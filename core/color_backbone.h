#pragma once
// A trivial, deterministic FeatureBackbone for tests and tools: each patch's feature is a
// fixed linear mix of the patch's centred mean colour. Patch (r, c) covers image rows
// [r H / h, (r + 1) H / h) and columns [c W / w, (c + 1) W / w); its mean RGB in [0, 1]^3
// minus 0.5 (centred, so cosine similarity tells colours apart) is m, and feature
// k = sum_c M[k][c] m_c with M[k][c] = ((k * 3 + c) * 2654435761 mod 1000) / 500 - 1 for
// k >= 3 and M = identity for k < 3 (the first channels are the centred colour itself).
// Not a vision model: it labels every result "color-pool (test)".
#include <vector>

#include "core/feature_backbone.h"

namespace gendp {

class ColorPoolBackbone final : public FeatureBackbone {
 public:
  // Throws InitError for non-positive sizes or a grid larger than the image.
  explicit ColorPoolBackbone(BackboneShape shape);
  const char* name() const override { return "color-pool (test)"; }
  BackboneShape shape() const override { return shape_; }
  StepStatus compute(const BackboneInput& in, FeatureGridSpan out) override;

 private:
  BackboneShape shape_;
  std::vector<float> mix_;  // dim x 3, made at init
};

}  // namespace gendp
