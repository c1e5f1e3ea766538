#pragma once
// The picture set of one semantic field (the paper's Figure 3 style), shared by
// `gendp viz field` (scene files) and `gendp viz field-episode` (recorded episodes):
//   field.npy                            the (3 + S, N) field
//   field_<view>_xyz.png                 points by height, over the dimmed view
//   field_<view>_channel<s>.png          points by semantic channel s (TURBO heatmap)
//   field.png                            the virtual camera's xyz + every channel, side by side
#include <span>
#include <string>
#include <vector>

#include "core/camera_model.h"
#include "core/image_view.h"
#include "core/semantic_field_config.h"

namespace gendp::tools {

struct PictureView {
  std::string name;
  CameraModel camera;
  ColorImageView color;  // may be empty (black background)
};

// Writes the set into out_dir (created); eye = the virtual camera position.
void write_field_pictures(const std::string& out_dir, std::span<const float> field,
                          const SemanticFieldConfig& config, const std::vector<PictureView>& views,
                          const std::vector<double>& eye, int radius);

}  // namespace gendp::tools
