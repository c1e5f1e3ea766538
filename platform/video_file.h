#pragma once
// RGB frames -> a video file (OpenCV's videoio: MPEG-4 in .mp4, Motion-JPEG in .avi).
#include <cstdint>
#include <string>
#include <vector>

namespace gendp {

// frames: height x width x 3 RGB each. InitError naming the file if it cannot be written,
// or if a frame has the wrong size.
void write_video(const std::string& path, const std::vector<std::vector<std::uint8_t>>& frames,
                 int height, int width, double fps);

// `count` frames evenly spaced over the clip (first and last included), tiled `columns` wide
// into one PNG with the frame index written on each: a rollout at a glance.
void write_contact_sheet(const std::string& path,
                         const std::vector<std::vector<std::uint8_t>>& frames, int height,
                         int width, int count = 8, int columns = 4);

}  // namespace gendp
