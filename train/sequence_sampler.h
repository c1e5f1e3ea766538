#pragma once
// Which frames a training sample reads: Diffusion Policy's sequence sampling. Every
// window of `horizon` frames that overlaps an episode by enough is a sample; windows that
// stick out of the episode by up to pad_before frames at the start or pad_after at the end
// are padded by repeating the first / last frame (pad_before = n_obs_steps - 1,
// pad_after = n_action_steps - 1 in the policy's config). Episodes are never mixed.
#include <cstdint>
#include <vector>

namespace gendp::train {

struct SampleWindow {
  int episode = 0;
  // Frames [buffer_begin, buffer_end) of the episode fill sample slots
  // [sample_begin, sample_end); slots before / after repeat the first / last read frame.
  std::int64_t buffer_begin = 0, buffer_end = 0;
  int sample_begin = 0, sample_end = 0;

  // Episode frame that sample slot `slot` (0 <= slot < horizon) shows.
  std::int64_t frame_of_slot(int slot) const {
    if (slot < sample_begin) return buffer_begin;
    if (slot >= sample_end) return buffer_end - 1;
    return buffer_begin + (slot - sample_begin);
  }
};

// episode_lengths[i] = frames of episode i; use[i] = whether it is in this split.
// Throws std::invalid_argument on horizon < 1 or a used episode of length 0.
std::vector<SampleWindow> make_sample_windows(const std::vector<std::int64_t>& episode_lengths,
                                              const std::vector<bool>& use, int horizon,
                                              int pad_before, int pad_after);

// Drawing windows with unequal weights: the windows whose current frame (sample slot
// `current_slot`, the last observed one) is before `start_frames` weigh `start_weight`, the
// others 1. An episode's first frames are where a policy must read the scene to choose its
// motion (Hang Mug: the wrist's turn towards the mug's handle); later frames can often be
// predicted from the robot's own motion alone, so uniform draws teach the start little.
// Returns the cumulative weights (back() = total), for pick_window.
std::vector<double> start_weighted_cdf(const std::vector<SampleWindow>& windows, int current_slot,
                                       std::int64_t start_frames, double start_weight);
// The window a uniform 32-bit word picks under cumulative weights `cdf` (non-empty).
std::int64_t pick_window(const std::vector<double>& cdf, std::uint32_t word);

// Held-out episodes for validation: round(n * ratio) of them (at least 1 when ratio > 0 and
// n > 1, never all), chosen by a seeded shuffle so the split is reproducible. Returns the
// mask of validation episodes.
std::vector<bool> validation_mask(int n_episodes, double ratio, std::uint64_t seed);

}  // namespace gendp::train
