#include "train/sequence_sampler.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "kernels/philox.h"

namespace gendp::train {

std::vector<SampleWindow> make_sample_windows(const std::vector<std::int64_t>& episode_lengths,
                                              const std::vector<bool>& use, int horizon,
                                              int pad_before, int pad_after) {
  if (horizon < 1) throw std::invalid_argument("sequence sampler: horizon must be >= 1");
  if (use.size() != episode_lengths.size()) {
    throw std::invalid_argument("sequence sampler: mask and episode list differ in length");
  }
  pad_before = std::clamp(pad_before, 0, horizon - 1);
  pad_after = std::clamp(pad_after, 0, horizon - 1);
  std::vector<SampleWindow> out;
  for (std::size_t e = 0; e < episode_lengths.size(); ++e) {
    if (!use[e]) continue;
    const std::int64_t len = episode_lengths[e];
    if (len < 1) {
      throw std::invalid_argument("sequence sampler: episode " + std::to_string(e) +
                                  " has no frames");
    }
    const std::int64_t first = -pad_before, last = len - horizon + pad_after;
    for (std::int64_t s = first; s <= last; ++s) {
      SampleWindow w;
      w.episode = static_cast<int>(e);
      w.buffer_begin = std::max<std::int64_t>(s, 0);
      w.buffer_end = std::min<std::int64_t>(s + horizon, len);
      w.sample_begin = static_cast<int>(w.buffer_begin - s);
      w.sample_end = horizon - static_cast<int>((s + horizon) - w.buffer_end);
      out.push_back(w);
    }
  }
  return out;
}

std::vector<double> start_weighted_cdf(const std::vector<SampleWindow>& windows, int current_slot,
                                       std::int64_t start_frames, double start_weight) {
  std::vector<double> cdf(windows.size());
  double total = 0;
  for (std::size_t i = 0; i < windows.size(); ++i) {
    total += windows[i].frame_of_slot(current_slot) < start_frames ? start_weight : 1.0;
    cdf[i] = total;
  }
  return cdf;
}

std::int64_t pick_window(const std::vector<double>& cdf, std::uint32_t word) {
  const double u = (static_cast<double>(word) + 0.5) / 4294967296.0 * cdf.back();
  const auto it = std::upper_bound(cdf.begin(), cdf.end(), u);
  return std::min<std::int64_t>(it - cdf.begin(), static_cast<std::int64_t>(cdf.size()) - 1);
}

std::vector<bool> validation_mask(int n_episodes, double ratio, std::uint64_t seed) {
  std::vector<bool> mask(static_cast<std::size_t>(std::max(n_episodes, 0)), false);
  if (n_episodes <= 1 || ratio <= 0) return mask;
  int n_val = static_cast<int>(std::lround(n_episodes * ratio));
  n_val = std::clamp(n_val, 1, n_episodes - 1);
  std::vector<int> order(n_episodes);
  std::iota(order.begin(), order.end(), 0);
  // Fisher-Yates with a counter-based generator: the same split on every platform.
  std::vector<std::uint32_t> words(static_cast<std::size_t>(n_episodes));
  kernels::philox_uint32(seed, /*stream=*/0x5e11u, 0, words);
  for (int i = n_episodes - 1; i > 0; --i) {
    const int j = static_cast<int>(words[i] % static_cast<std::uint32_t>(i + 1));
    std::swap(order[i], order[j]);
  }
  for (int i = 0; i < n_val; ++i) mask[order[i]] = true;
  return mask;
}

}  // namespace gendp::train
