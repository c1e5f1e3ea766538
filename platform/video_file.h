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

}  // namespace gendp
