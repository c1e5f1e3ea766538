#include "platform/video_file.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/init_error.h"

namespace gendp {

void write_video(const std::string& path, const std::vector<std::vector<std::uint8_t>>& frames,
                 int height, int width, double fps) {
  const bool avi = path.size() > 4 && path.substr(path.size() - 4) == ".avi";
  const int fourcc = avi ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                         : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  cv::VideoWriter out(path, fourcc, fps, cv::Size(width, height));
  if (!out.isOpened()) throw InitError("video '" + path + "': cannot open for writing");
  cv::Mat bgr;
  const std::size_t bytes = static_cast<std::size_t>(height) * static_cast<std::size_t>(width) * 3;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (frames[k].size() != bytes) {
      throw InitError("video '" + path + "': frame " + std::to_string(k) + " has " +
                      std::to_string(frames[k].size()) + " bytes, expected " +
                      std::to_string(bytes));
    }
    const cv::Mat rgb(height, width, CV_8UC3, const_cast<std::uint8_t*>(frames[k].data()));
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    out.write(bgr);
  }
}

}  // namespace gendp
