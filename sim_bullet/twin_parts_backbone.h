#pragma once
// The `twin-parts` feature backbone: a SIMULATED stand-in for DINOv2 that turns the twin's
// rendered part and instance labels into patch descriptors with DINOv2-like cross-instance
// part consistency. It is not a vision model; results made with it say "twin-parts
// (simulated DINOv2 stand-in)".
//
// Per pixel with part p (of category c(p)) and instance i the descriptor is
//     f = w_category * C[c(p)] + w_part * P[p] + w_instance * I[i]
// where C, P, I are fixed random unit vectors (Philox, seed `embedding_seed`; nearly
// orthogonal in D = 384 dimensions). A patch cell (the spec's (H/10, W/10) grid: cell
// (gy, gx) covers rows [gy*H/gh, (gy+1)*H/gh) and the matching columns) averages the pixel
// descriptors and adds w_noise * N, N a unit noise vector picked by hashing the view index,
// the cell and the cell's colour pixels (so the same image gives the same features, a
// changed image other noise). With the defaults, for cells fully on one part:
//     same part, other instance     cos = (wc^2 + wp^2) / S  ~ 0.78   (DINOv2: ~0.6-0.8)
//     other part, same instance     cos = (wc^2 + wi^2) / S  ~ 0.22
//     other part, other instance    cos = wc^2 / S           ~ 0.11   (DINOv2: ~0-0.3)
// Cells that mix parts (edges, thin handles) fall in between: measured over rendered mugs
// (cells >= 50 % one part) handle-handle 0.69, body-body 0.71, handle-body 0.27.
//     other category                cos ~ 0
// with S = wc^2 + wp^2 + wi^2 + wn^2 (tests/sim/twin_parts_backbone_test.cpp measures them).
//
// Memory: every table is built in the constructor; compute() allocates nothing and never
// throws. Bad input (null images, sizes other than the configured ones, labels outside the
// tables) is reported through StepStatus.
#include <cstdint>
#include <vector>

#include "core/feature_backbone.h"

namespace gendp::sim {

struct TwinPartsConfig {
  int image_h = 240, image_w = 320;
  int grid_h = 0, grid_w = 0;  // 0: the spec default (H/10, W/10)
  int dim = 384;
  std::uint64_t embedding_seed = 0x7477696E;  // "twin"
  float w_category = 0.3f, w_part = 0.75f, w_instance = 0.3f, w_noise = 0.3f;
  int max_instance_label = 1024;  // instance labels must be < this
  int noise_bank = 512;           // unit noise vectors; a cell mixes two of them
  // Throws InitError naming the field.
  void validate() const;
};

class TwinPartsBackbone final : public FeatureBackbone {
 public:
  explicit TwinPartsBackbone(const TwinPartsConfig& config = {});
  const char* name() const override { return "twin-parts (simulated DINOv2 stand-in)"; }
  BackboneShape shape() const override { return shape_; }
  StepStatus compute(const BackboneInput& in, FeatureGridSpan out) override;

  // The noise-free descriptor of one (part, instance) pixel, D floats (for tests and for
  // making reference descriptors without rendering). Unknown labels give kBadInput.
  StepStatus pixel_descriptor(std::uint16_t part, std::uint16_t instance, float* out) const;
  // A reference descriptor for `part` (spec §3 in spirit): the mean noise-free descriptor
  // over the given instance labels (e.g. the train instances), D floats. Refs made this
  // way from train instances carry no test instance's appearance component.
  StepStatus part_reference(std::uint16_t part, const std::uint16_t* instances, int count,
                            float* out) const;

 private:
  TwinPartsConfig config_;
  BackboneShape shape_;
  std::vector<float> category_;  // categories x D
  std::vector<float> part_;      // parts x D (already including w_category * C + w_part * P)
  std::vector<float> instance_;  // max_instance_label x D (w_instance * I)
  std::vector<float> noise_;     // noise_bank x D (w_noise * unit / sqrt 2)
  // Per-cell label histogram scratch.
  struct Bin {
    std::uint16_t part, instance;
    std::uint32_t count;
  };
  std::vector<Bin> bins_;
};

}  // namespace gendp::sim
