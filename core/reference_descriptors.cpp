#include "core/reference_descriptors.h"

#include <cmath>

#include "core/init_error.h"
#include "core/npy.h"

namespace gendp {

ReferenceDescriptors load_reference_descriptors(const std::string& path, int num_semantic,
                                                int feature_dim) {
  NpyArray a = read_npy_f32(path);
  const std::string p = "reference descriptors '" + path + "': ";
  if (a.shape.size() != 2) {
    throw InitError(p + "expected a 2-D (S, D) array, the file has " +
                    std::to_string(a.shape.size()) + " dimensions");
  }
  if (a.shape[0] != num_semantic || a.shape[1] != feature_dim) {
    throw InitError(p + "shape (" + std::to_string(a.shape[0]) + ", " + std::to_string(a.shape[1]) +
                    "), the config expects (num_semantic = " + std::to_string(num_semantic) +
                    ", feature_dim = " + std::to_string(feature_dim) + ")");
  }
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    if (!std::isfinite(a.data[i])) {
      throw InitError(p + "descriptor " + std::to_string(i / feature_dim) +
                      " has a non-finite value at " + std::to_string(i % feature_dim));
    }
  }
  return {num_semantic, feature_dim, std::move(a.data)};
}

void save_reference_descriptors(const std::string& path, const ReferenceDescriptors& d) {
  const std::int64_t shape[2] = {d.count, d.dim};
  write_npy_f32(path, shape, d.data);
}

void patch_under_click(const BackboneShape& s, double u, double v, int* row, int* col) {
  *row = static_cast<int>(std::floor(v * s.grid_h / s.image_h));
  *col = static_cast<int>(std::floor(u * s.grid_w / s.image_w));
}

ReferenceDescriptors compute_reference_descriptors(
    FeatureBackbone& backbone, std::span<const ColorImageView> images,
    const std::vector<std::vector<DescriptorClick>>& clicks) {
  const BackboneShape s = backbone.shape();
  const std::string who =
      std::string("reference descriptors (backbone '") + backbone.name() + "'): ";
  if (clicks.empty()) throw InitError(who + "no descriptors requested");
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (images[i].height != s.image_h || images[i].width != s.image_w || !images[i].rgb) {
      throw InitError(who + "image " + std::to_string(i) + " is " +
                      std::to_string(images[i].height) + "x" + std::to_string(images[i].width) +
                      ", the backbone takes " + std::to_string(s.image_h) + "x" +
                      std::to_string(s.image_w));
    }
  }
  // Check every click before running the backbone.
  for (std::size_t d = 0; d < clicks.size(); ++d) {
    if (clicks[d].empty())
      throw InitError(who + "descriptor " + std::to_string(d) + " has no click");
    for (std::size_t c = 0; c < clicks[d].size(); ++c) {
      const DescriptorClick& k = clicks[d][c];
      const std::string at = "descriptor " + std::to_string(d) + " click " + std::to_string(c);
      if (k.image < 0 || static_cast<std::size_t>(k.image) >= images.size()) {
        throw InitError(who + at + ": image " + std::to_string(k.image) + " of " +
                        std::to_string(images.size()));
      }
      if (!(k.u >= 0 && k.u < s.image_w && k.v >= 0 && k.v < s.image_h)) {
        throw InitError(who + at + ": pixel (" + std::to_string(k.u) + ", " + std::to_string(k.v) +
                        ") is outside the " + std::to_string(s.image_w) + "x" +
                        std::to_string(s.image_h) + " image");
      }
    }
  }
  const std::size_t cell = static_cast<std::size_t>(s.dim);
  std::vector<float> grid(static_cast<std::size_t>(s.grid_h) * s.grid_w * cell);
  std::vector<double> sum(clicks.size() * cell, 0.0);
  for (std::size_t i = 0; i < images.size(); ++i) {
    bool used = false;
    for (const auto& list : clicks)
      for (const DescriptorClick& k : list) used |= static_cast<std::size_t>(k.image) == i;
    if (!used) continue;
    BackboneInput in;
    in.color = images[i];
    in.view_index = static_cast<int>(i);
    const StepStatus st =
        backbone.compute(in, FeatureGridSpan{grid.data(), s.grid_h, s.grid_w, s.dim});
    if (!st.ok()) {
      throw InitError(who + "image " + std::to_string(i) + ": " + step_code_name(st.code) + " (" +
                      st.detail + ")");
    }
    for (std::size_t d = 0; d < clicks.size(); ++d) {
      for (const DescriptorClick& k : clicks[d]) {
        if (static_cast<std::size_t>(k.image) != i) continue;
        int row, col;
        patch_under_click(s, k.u, k.v, &row, &col);
        const float* f = grid.data() + (static_cast<std::size_t>(row) * s.grid_w + col) * cell;
        for (std::size_t j = 0; j < cell; ++j) sum[d * cell + j] += f[j];
      }
    }
  }
  ReferenceDescriptors out{static_cast<int>(clicks.size()), s.dim,
                           std::vector<float>(clicks.size() * cell)};
  for (std::size_t d = 0; d < clicks.size(); ++d) {
    for (std::size_t j = 0; j < cell; ++j) {
      out.data[d * cell + j] = static_cast<float>(sum[d * cell + j] / clicks[d].size());
    }
  }
  return out;
}

}  // namespace gendp
