#pragma once
// Reference descriptors of a category (spec §3): S descriptors of dimension D, stored as an
// (S, D) float32 .npy file exactly like the GenDP authors' sel_feats/<object>.npy
// (np.save of a float32 array), so their files load as they are and ours load in NumPy.
//
// A descriptor is made from clicks: one keypoint per reference image (the authors use 4
// images per category); each click selects the feature of the backbone patch under it and
// the selected features are averaged.
#include <span>
#include <string>
#include <vector>

#include "core/feature_backbone.h"
#include "core/image_view.h"

namespace gendp {

// Row-major S x D.
struct ReferenceDescriptors {
  int count = 0, dim = 0;
  std::vector<float> data;
};

// Throws InitError naming the file when it is not an (S, D) '<f4' array with
// S == num_semantic and D == feature_dim, or holds a non-finite value.
ReferenceDescriptors load_reference_descriptors(const std::string& path, int num_semantic,
                                                int feature_dim);
void save_reference_descriptors(const std::string& path, const ReferenceDescriptors& d);

// One click: pixel (u = column, v = row) in reference image `image`.
struct DescriptorClick {
  int image = 0;
  double u = 0, v = 0;
};

// The patch under pixel (u, v) of an image_w x image_h image on a grid_w x grid_h patch
// grid: (floor(v * grid_h / image_h), floor(u * grid_w / image_w)).
void patch_under_click(const BackboneShape& shape, double u, double v, int* row, int* col);

// clicks[s] lists the clicks of descriptor s (at least one). Every image must have the
// backbone's input size. Runs the backbone once per image (init time, allocates) and
// throws InitError naming the descriptor and click for a click outside its image, an image
// index out of range, a size mismatch, or a backbone failure.
ReferenceDescriptors compute_reference_descriptors(
    FeatureBackbone& backbone, std::span<const ColorImageView> images,
    const std::vector<std::vector<DescriptorClick>>& clicks);

}  // namespace gendp
