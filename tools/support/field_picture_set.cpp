#include "support/field_picture_set.h"

#include <filesystem>

#include "core/npy.h"
#include "platform/field_pictures.h"

namespace gendp::tools {

void write_field_pictures(const std::string& out, std::span<const float> o,
                          const SemanticFieldConfig& c, const std::vector<PictureView>& views,
                          const std::vector<double>& eye, int radius) {
  namespace fs = std::filesystem;
  fs::create_directories(out);
  auto join = [&](const std::string& name) { return (fs::path(out) / name).string(); };
  const std::int64_t n = c.num_points;
  const std::int64_t shape[2] = {c.output_channels(), n};
  write_npy_f32(join("field.npy"), shape, o);
  const kernels::PointsView pts{o.data(), o.data() + n, o.data() + 2 * n, n};
  const double target[3] = {(c.workspace.min[0] + c.workspace.max[0]) / 2.0,
                            (c.workspace.min[1] + c.workspace.max[1]) / 2.0, 0.05};
  std::vector<PictureView> cams = views;
  cams.push_back({"virtual", look_at_camera(eye.data(), target, 640, 480, 55.0), {}});
  const auto xyz_colours = height_colours(pts.z, n, c.workspace.min[2], 0.25f);
  std::vector<cv::Mat> summary;
  for (const PictureView& v : cams) {
    cv::Mat background;
    if (v.color.rgb != nullptr) background = color_picture(v.color) * 0.3;
    const cv::Mat xyz = splat_points(v.camera, pts, xyz_colours, radius, background);
    write_png(join("field_" + v.name + "_xyz.png"), xyz);
    if (v.name == "virtual") summary.push_back(xyz);
    for (int ch = 0; ch < c.num_semantic; ++ch) {
      const cv::Mat heat = splat_points(v.camera, pts, heatmap_colours(o.data() + (3 + ch) * n, n),
                                        radius, background);
      write_png(join("field_" + v.name + "_channel" + std::to_string(ch) + ".png"), heat);
      if (v.name == "virtual") summary.push_back(heat);
    }
  }
  write_png(join("field.png"), tile_pictures(summary, static_cast<int>(summary.size())));
}

}  // namespace gendp::tools
