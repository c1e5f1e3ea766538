#pragma once
// Non-owning views of the images a control step reads. Row-major, tightly packed; the
// owner (camera adapter, twin, episode reader) keeps the pixels alive for the step.
#include <cstdint>

namespace gendp {

// H x W x 3 RGB, uint8.
struct ColorImageView {
  const std::uint8_t* rgb = nullptr;
  int height = 0, width = 0;
};

// H x W depth in millimetres, uint16; 0 = no reading (spec §1.2).
struct DepthImageView {
  const std::uint16_t* mm = nullptr;
  int height = 0, width = 0;
};

// H x W per-pixel labels (the twin's part or instance ids; simulated scenes only).
struct LabelImageView {
  const std::uint16_t* labels = nullptr;
  int height = 0, width = 0;
};

// h x w x D feature grid, float32, channel fastest (the layout DINOv2 patch tokens reshape to).
struct FeatureGridView {
  const float* data = nullptr;
  int h = 0, w = 0, dim = 0;
};

struct FeatureGridSpan {
  float* data = nullptr;
  int h = 0, w = 0, dim = 0;
  operator FeatureGridView() const { return {data, h, w, dim}; }
};

}  // namespace gendp
