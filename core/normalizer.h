#pragma once
// Per-dimension min/max normaliser to [-1, 1] (Diffusion Policy's LinearNormalizer in "limits"
// mode, output range [-1, 1], range_eps 1e-4):
//   scale_d  = 2 / (max_d - min_d),         offset_d = -1 - scale_d · min_d
//   a dimension whose range is below 1e-4 is only centred: scale_d = 1, offset_d = -min_d
//   normalize:   y = x · scale + offset      unnormalize: x = (y - offset) / scale
// Scale and offset are float, computed in float in that order (as PyTorch does on float32
// statistics), so both implementations agree bit for bit.
#include <span>
#include <vector>

namespace gendp {

inline constexpr float kNormalizerRangeEps = 1e-4f;

class MinMaxNormalizer {
 public:
  MinMaxNormalizer() = default;
  // InitError if the sizes differ, the statistics are empty or not finite, or min > max
  // (naming `what` and the dimension).
  MinMaxNormalizer(std::span<const float> min, std::span<const float> max,
                   const char* what = "normalizer");

  std::size_t dim() const { return scale_.size(); }
  std::span<const float> min() const { return min_; }
  std::span<const float> max() const { return max_; }
  std::span<const float> scale() const { return scale_; }
  std::span<const float> offset() const { return offset_; }

  // x and y hold rows of dim() values (any number of rows); they may be the same array.
  // Allocation-free; sizes must be multiples of dim() (false otherwise, nothing written).
  bool normalize(std::span<const float> x, std::span<float> y) const;
  bool unnormalize(std::span<const float> y, std::span<float> x) const;

 private:
  std::vector<float> min_, max_, scale_, offset_;
};

}  // namespace gendp
