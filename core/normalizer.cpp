#include "core/normalizer.h"

#include <cmath>
#include <string>

#include "core/init_error.h"

namespace gendp {

MinMaxNormalizer::MinMaxNormalizer(std::span<const float> min, std::span<const float> max,
                                   const char* what)
    : min_(min.begin(), min.end()), max_(max.begin(), max.end()) {
  if (min.size() != max.size() || min.empty()) {
    throw InitError(std::string(what) + ": min has " + std::to_string(min.size()) +
                    " values and max " + std::to_string(max.size()) +
                    " (they must match and be non-empty)");
  }
  scale_.resize(min.size());
  offset_.resize(min.size());
  for (std::size_t d = 0; d < min.size(); ++d) {
    if (!std::isfinite(min[d]) || !std::isfinite(max[d]) || min[d] > max[d]) {
      throw InitError(std::string(what) + ": dimension " + std::to_string(d) + " has min " +
                      std::to_string(min[d]) + " and max " + std::to_string(max[d]) +
                      " (need finite min <= max)");
    }
    const float range = max[d] - min[d];
    if (range < kNormalizerRangeEps) {
      scale_[d] = 1.0f;
      offset_[d] = 0.0f - min[d];
    } else {
      scale_[d] = 2.0f / range;
      offset_[d] = -1.0f - scale_[d] * min[d];
    }
  }
}

bool MinMaxNormalizer::normalize(std::span<const float> x, std::span<float> y) const {
  const std::size_t d = dim();
  if (d == 0 || x.size() != y.size() || x.size() % d != 0) return false;
  for (std::size_t i = 0; i < x.size(); ++i) y[i] = x[i] * scale_[i % d] + offset_[i % d];
  return true;
}

bool MinMaxNormalizer::unnormalize(std::span<const float> y, std::span<float> x) const {
  const std::size_t d = dim();
  if (d == 0 || x.size() != y.size() || y.size() % d != 0) return false;
  for (std::size_t i = 0; i < y.size(); ++i) x[i] = (y[i] - offset_[i % d]) / scale_[i % d];
  return true;
}

}  // namespace gendp
