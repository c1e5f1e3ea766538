#pragma once
// Pictures of a semantic field and of the views it was built from (OpenCV; PNG out), like
// the GenDP paper's Figure 3: points splatted into a recorded view or a virtual camera,
// coloured by one semantic channel as a heatmap, or by height for the xyz-only picture; and
// the V colour / depth images side by side.
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "core/camera_model.h"
#include "core/image_view.h"
#include "kernels/geometry.h"

namespace gendp {

// RGB view -> BGR image (OpenCV's order).
cv::Mat color_picture(const ColorImageView& rgb);
// uint16 mm depth -> TURBO colour map over [0, max_mm]; no reading (0) is black.
cv::Mat depth_picture(const DepthImageView& depth, int max_mm = 2000);
// Images next to each other (each resized to the first one's height), in `columns`
// columns per row; empty cells are black.
cv::Mat tile_pictures(const std::vector<cv::Mat>& images, int columns);

// Per-point BGR colours.
std::vector<cv::Vec3b> heatmap_colours(const float* values, std::int64_t n);  // [0, 1], TURBO
std::vector<cv::Vec3b> height_colours(const float* z, std::int64_t n, float z_min, float z_max);

// Splats points as discs of `radius` pixels into the camera's image with a depth buffer
// (the nearest point wins), over `background` (same size, BGR) or black.
cv::Mat splat_points(const CameraModel& camera, kernels::PointsView points,
                     const std::vector<cv::Vec3b>& colours, int radius,
                     const cv::Mat& background = cv::Mat());

// A pinhole camera at `eye` looking at `target` (world z up), horizontal field of view in
// degrees.
CameraModel look_at_camera(const double eye[3], const double target[3], int width, int height,
                           double fov_deg);

// Writes a PNG; throws std::runtime_error naming the path when it fails.
void write_png(const std::string& path, const cv::Mat& image);

// Reads a colour PNG/JPEG (RGB, row-major) or a 16-bit depth PNG (mm); throws
// std::runtime_error naming the path and what is wrong (missing, wrong channels/depth).
std::vector<std::uint8_t> read_rgb(const std::string& path, int* height, int* width);
std::vector<std::uint16_t> read_depth_png(const std::string& path, int* height, int* width);

}  // namespace gendp
