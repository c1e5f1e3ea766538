#include "platform/field_pictures.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

namespace gendp {
namespace {

TEST(FieldPictures, SplatsAtTheProjectionWithDepthOrder) {
  const double eye[3] = {0, 0, 1}, target[3] = {0, 0.0001, 0};
  const CameraModel cam = look_at_camera(eye, target, 64, 48, 60.0);
  // Two points on the optical axis: the nearer one must win; a third behind the camera is
  // not drawn.
  float x[3] = {0, 0, 0}, y[3] = {0, 0, 0}, z[3] = {0.5f, 0.0f, 2.0f};
  const std::vector<cv::Vec3b> colours = {{0, 0, 255}, {0, 255, 0}, {255, 0, 0}};
  const cv::Mat im = splat_points(cam, {x, y, z, 3}, colours, 1);
  ASSERT_EQ(im.rows, 48);
  ASSERT_EQ(im.cols, 64);
  const float u = cam.intrinsics.cx, v = cam.intrinsics.cy;
  const cv::Vec3b centre =
      im.at<cv::Vec3b>(static_cast<int>(std::lround(v)), static_cast<int>(std::lround(u)));
  EXPECT_EQ(centre, cv::Vec3b(0, 0, 255));
  int lit = 0;
  for (int r = 0; r < im.rows; ++r)
    for (int c = 0; c < im.cols; ++c) lit += im.at<cv::Vec3b>(r, c) != cv::Vec3b(0, 0, 0);
  EXPECT_EQ(lit, 5);  // one disc of radius 1
}

TEST(FieldPictures, HeatmapAndHeightColoursAreMonotoneMaps) {
  const float v[3] = {0.0f, 1.0f, NAN};
  const auto c = heatmap_colours(v, 3);
  EXPECT_NE(c[0], c[1]);
  EXPECT_EQ(c[2], c[0]);  // NaN shows as 0
  const float z[2] = {0.0f, 0.5f};
  const auto h = height_colours(z, 2, 0.0f, 0.5f);
  EXPECT_NE(h[0], h[1]);
}

TEST(FieldPictures, DepthPngRoundTripAndErrors) {
  const std::string dir = (std::filesystem::temp_directory_path() / "gendp_pictures").string();
  std::filesystem::create_directories(dir);
  std::vector<std::uint16_t> d(6 * 4);
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = static_cast<std::uint16_t>(i * 997);
  write_png(dir + "/d.png", cv::Mat(4, 6, CV_16UC1, d.data()));
  int h, w;
  EXPECT_EQ(read_depth_png(dir + "/d.png", &h, &w), d);
  EXPECT_EQ(h, 4);
  EXPECT_EQ(w, 6);
  write_png(dir + "/c.png", cv::Mat(4, 6, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_THROW(read_depth_png(dir + "/c.png", &h, &w), std::runtime_error);
  const std::vector<std::uint8_t> rgb = read_rgb(dir + "/c.png", &h, &w);
  EXPECT_EQ(rgb[0], 3);  // BGR on disk -> RGB
  EXPECT_THROW(read_rgb(dir + "/missing.png", &h, &w), std::runtime_error);
  EXPECT_THROW(write_png("/nonexistent/dir/x.png", cv::Mat(2, 2, CV_8UC3)), std::runtime_error);
  const cv::Mat tiled = tile_pictures({cv::Mat(4, 6, CV_8UC3), cv::Mat(8, 6, CV_8UC3)}, 2);
  EXPECT_EQ(tiled.rows, 4);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gendp
