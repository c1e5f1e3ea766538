#include "platform/video_file.h"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>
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

void write_contact_sheet(const std::string& path,
                         const std::vector<std::vector<std::uint8_t>>& frames, int height,
                         int width, int count, int columns) {
  if (frames.empty() || count < 1 || columns < 1) {
    throw InitError("contact sheet '" + path + "': no frames");
  }
  count = std::min<int>(count, static_cast<int>(frames.size()));
  const int rows = (count + columns - 1) / columns;
  cv::Mat sheet(rows * height, columns * width, CV_8UC3, cv::Scalar(0, 0, 0));
  const std::size_t bytes = static_cast<std::size_t>(height) * static_cast<std::size_t>(width) * 3;
  for (int k = 0; k < count; ++k) {
    const std::size_t f =
        count == 1 ? 0 : static_cast<std::size_t>(k) * (frames.size() - 1) / (count - 1);
    if (frames[f].size() != bytes) {
      throw InitError("contact sheet '" + path + "': frame " + std::to_string(f) +
                      " has the wrong size");
    }
    const cv::Mat rgb(height, width, CV_8UC3, const_cast<std::uint8_t*>(frames[f].data()));
    cv::Mat tile = sheet(cv::Rect((k % columns) * width, (k / columns) * height, width, height));
    cv::cvtColor(rgb, tile, cv::COLOR_RGB2BGR);
    cv::putText(tile, "t=" + std::to_string(f), cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(255, 255, 255), 1);
  }
  if (!cv::imwrite(path, sheet)) throw InitError("contact sheet '" + path + "': cannot write");
}

}  // namespace gendp
