#include "platform/field_pictures.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace gendp {

cv::Mat color_picture(const ColorImageView& rgb) {
  cv::Mat m(rgb.height, rgb.width, CV_8UC3, const_cast<std::uint8_t*>(rgb.rgb));
  cv::Mat bgr;
  cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

cv::Mat depth_picture(const DepthImageView& depth, int max_mm) {
  cv::Mat d(depth.height, depth.width, CV_16UC1, const_cast<std::uint16_t*>(depth.mm));
  cv::Mat scaled;
  d.convertTo(scaled, CV_8UC1, 255.0 / std::max(max_mm, 1));
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), d == 0);
  return colour;
}

cv::Mat tile_pictures(const std::vector<cv::Mat>& images, int columns) {
  if (images.empty()) return cv::Mat();
  columns = std::max(1, std::min(columns, static_cast<int>(images.size())));
  const int h = images[0].rows;
  std::vector<cv::Mat> scaled;
  int w = 0;
  for (const cv::Mat& im : images) {
    cv::Mat s;
    cv::resize(im, s, cv::Size(std::max(1, im.cols * h / std::max(im.rows, 1)), h), 0, 0,
               cv::INTER_NEAREST);
    w = std::max(w, s.cols);
    scaled.push_back(s);
  }
  const int rows = (static_cast<int>(images.size()) + columns - 1) / columns;
  cv::Mat out(rows * h, columns * w, CV_8UC3, cv::Scalar(0, 0, 0));
  for (std::size_t i = 0; i < scaled.size(); ++i) {
    const int r = static_cast<int>(i) / columns, c = static_cast<int>(i) % columns;
    scaled[i].copyTo(out(cv::Rect(c * w, r * h, scaled[i].cols, h)));
  }
  return out;
}

std::vector<cv::Vec3b> heatmap_colours(const float* values, std::int64_t n) {
  cv::Mat v(1, static_cast<int>(n), CV_8UC1);
  for (std::int64_t i = 0; i < n; ++i) {
    const float x = std::isfinite(values[i]) ? std::clamp(values[i], 0.0f, 1.0f) : 0.0f;
    v.at<std::uint8_t>(0, static_cast<int>(i)) = static_cast<std::uint8_t>(std::lround(x * 255));
  }
  cv::Mat c;
  cv::applyColorMap(v, c, cv::COLORMAP_TURBO);
  std::vector<cv::Vec3b> out(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) out[i] = c.at<cv::Vec3b>(0, static_cast<int>(i));
  return out;
}

std::vector<cv::Vec3b> height_colours(const float* z, std::int64_t n, float z_min, float z_max) {
  std::vector<float> t(static_cast<std::size_t>(n));
  const float span = std::max(z_max - z_min, 1e-6f);
  for (std::int64_t i = 0; i < n; ++i) t[i] = (z[i] - z_min) / span;
  cv::Mat v(1, static_cast<int>(n), CV_8UC1);
  for (std::int64_t i = 0; i < n; ++i) {
    v.at<std::uint8_t>(0, static_cast<int>(i)) =
        static_cast<std::uint8_t>(std::lround(std::clamp(t[i], 0.0f, 1.0f) * 255));
  }
  cv::Mat c;
  cv::applyColorMap(v, c, cv::COLORMAP_VIRIDIS);
  std::vector<cv::Vec3b> out(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) out[i] = c.at<cv::Vec3b>(0, static_cast<int>(i));
  return out;
}

cv::Mat splat_points(const CameraModel& cam, kernels::PointsView p,
                     const std::vector<cv::Vec3b>& colours, int radius, const cv::Mat& background) {
  cv::Mat out = background.empty() ? cv::Mat(cam.height, cam.width, CV_8UC3, cv::Scalar(0, 0, 0))
                                   : background.clone();
  cv::Mat zbuf(cam.height, cam.width, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  const float* r = cam.world_to_camera.r;
  const float* t = cam.world_to_camera.t;
  for (std::int64_t i = 0; i < p.n; ++i) {
    const float cx = r[0] * p.x[i] + r[1] * p.y[i] + r[2] * p.z[i] + t[0];
    const float cy = r[3] * p.x[i] + r[4] * p.y[i] + r[5] * p.z[i] + t[1];
    const float cz = r[6] * p.x[i] + r[7] * p.y[i] + r[8] * p.z[i] + t[2];
    if (!(cz > 1e-4f)) continue;
    const float u = cam.intrinsics.fx * cx / cz + cam.intrinsics.cx;
    const float v = cam.intrinsics.fy * cy / cz + cam.intrinsics.cy;
    if (!std::isfinite(u) || !std::isfinite(v)) continue;
    const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
    for (int dv = -radius; dv <= radius; ++dv) {
      for (int du = -radius; du <= radius; ++du) {
        if (du * du + dv * dv > radius * radius) continue;
        const int x = iu + du, y = iv + dv;
        if (x < 0 || y < 0 || x >= cam.width || y >= cam.height) continue;
        float& z = zbuf.at<float>(y, x);
        if (cz < z) {
          z = cz;
          out.at<cv::Vec3b>(y, x) = colours[static_cast<std::size_t>(i)];
        }
      }
    }
  }
  return out;
}

CameraModel look_at_camera(const double eye[3], const double target[3], int width, int height,
                           double fov_deg) {
  double z[3], x[3], y[3];
  double n = 0;
  for (int a = 0; a < 3; ++a) {
    z[a] = target[a] - eye[a];
    n += z[a] * z[a];
  }
  n = std::sqrt(n);
  for (double& c : z) c /= n;
  x[0] = z[1];  // z x up, up = +z
  x[1] = -z[0];
  x[2] = 0;
  double nx = std::hypot(x[0], x[1]);
  if (nx < 1e-9) {  // looking straight down or up
    x[0] = 1;
    x[1] = 0;
    nx = 1;
  }
  x[0] /= nx;
  x[1] /= nx;
  y[0] = z[1] * x[2] - z[2] * x[1];
  y[1] = z[2] * x[0] - z[0] * x[2];
  y[2] = z[0] * x[1] - z[1] * x[0];
  const double f = 0.5 * width / std::tan(0.5 * fov_deg * M_PI / 180.0);
  const Matrix3Rows k = {f, 0, (width - 1) / 2.0, 0, f, (height - 1) / 2.0, 0, 0, 1};
  Matrix4Rows m{};
  const double* rows[3] = {x, y, z};
  for (int i = 0; i < 3; ++i) {
    double t = 0;
    for (int a = 0; a < 3; ++a) {
      m[i * 4 + a] = rows[i][a];
      t -= rows[i][a] * eye[a];
    }
    m[i * 4 + 3] = t;
  }
  m[15] = 1;
  return CameraModel::make("virtual", k, m, width, height);
}

void write_png(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot write '" + path + "': " + e.what());
  }
  if (!ok) throw std::runtime_error("cannot write '" + path + "'");
}

std::vector<std::uint8_t> read_rgb(const std::string& path, int* height, int* width) {
  const cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  if (bgr.empty()) throw std::runtime_error("cannot read image '" + path + "'");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  *height = rgb.rows;
  *width = rgb.cols;
  return std::vector<std::uint8_t>(rgb.data, rgb.data + rgb.total() * 3);
}

std::vector<std::uint16_t> read_depth_png(const std::string& path, int* height, int* width) {
  const cv::Mat d = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (d.empty()) throw std::runtime_error("cannot read depth image '" + path + "'");
  if (d.type() != CV_16UC1) {
    throw std::runtime_error("depth image '" + path +
                             "' must be a single-channel 16-bit PNG of millimetres");
  }
  *height = d.rows;
  *width = d.cols;
  const cv::Mat c = d.isContinuous() ? d : d.clone();
  return std::vector<std::uint16_t>(c.ptr<std::uint16_t>(), c.ptr<std::uint16_t>() + c.total());
}

}  // namespace gendp
