// gendp render-catalog --out DIR [--category mug]
// Renders every catalog instance (train and test) from a close camera: a colour row and a
// part-label row per instance, tiled into DIR/catalog_<category>.png. A visual check of the
// procedural instances and of their part labels (the twin-parts backbone's input).
#include <CLI/CLI.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "platform/field_pictures.h"
#include "sim_bullet/camera_rig.h"
#include "sim_bullet/object_catalog.h"
#include "sim_bullet/rasterizer.h"

namespace gendp::tools {
namespace {

using namespace gendp::sim;

cv::Mat part_picture(const std::vector<std::uint16_t>& part, int h, int w) {
  static const std::array<cv::Vec3b, kPartCount> kColours = {
      cv::Vec3b{0, 0, 0},      cv::Vec3b{200, 120, 60}, cv::Vec3b{40, 40, 230},
      cv::Vec3b{60, 200, 240}, cv::Vec3b{160, 60, 160}, cv::Vec3b{40, 40, 230},
      cv::Vec3b{200, 120, 60}, cv::Vec3b{60, 200, 60},  cv::Vec3b{40, 40, 230},
      cv::Vec3b{200, 120, 60}, cv::Vec3b{200, 120, 60}, cv::Vec3b{40, 40, 230},
      cv::Vec3b{60, 200, 60},  cv::Vec3b{90, 90, 90},   cv::Vec3b{220, 220, 220}};
  cv::Mat m(h, w, CV_8UC3);
  for (int i = 0; i < h * w; ++i) m.at<cv::Vec3b>(i / w, i % w) = kColours[part[i] % kPartCount];
  return m;
}

void run(const std::string& out, const std::string& only) {
  ObjectCatalog cat;
  std::filesystem::create_directories(out);
  const Category cats[] = {Category::kMug, Category::kPencil, Category::kSharpener,
                           Category::kMugTree};
  bool any = false;
  for (Category c : cats) {
    if (!only.empty() && only != category_name(c)) continue;
    any = true;
    std::vector<std::string> ids = cat.ids(c, Split::kTrain);
    for (const auto& id : cat.ids(c, Split::kTest)) ids.push_back(id);
    CameraRigConfig close;
    const bool tall = c == Category::kMugTree, long_obj = c == Category::kPencil;
    close.target = {0.0, 0.0, tall ? 0.15 : 0.04};
    close.radius = tall ? 0.55 : long_obj ? 0.2 : 0.17;
    close.bottom_azimuth_deg = close.top_azimuth_deg = 30;
    close.top_height = tall ? 0.4 : 0.16;
    const sim::CameraModel cam = make_camera_rig(close)[2];
    Rasterizer raster({});
    std::vector<cv::Mat> colour, parts;
    for (const auto& id : ids) {
      const ObjectInstance inst = cat.make(id);
      Scene scene;
      scene.objects.push_back(
          {&inst.mesh, RigidTransform::from_yaw(0.4, {0, 0, inst.physics.rest_height}), 1});
      RenderedView v(cam.height, cam.width);
      raster.render(scene, cam, Lighting{}, v.outputs());
      colour.push_back(color_picture({v.rgb.data(), v.height, v.width}));
      parts.push_back(part_picture(v.part, v.height, v.width));
    }
    std::vector<cv::Mat> tiles = colour;
    tiles.insert(tiles.end(), parts.begin(), parts.end());
    const std::string path =
        (std::filesystem::path(out) / ("catalog_" + std::string(category_name(c)) + ".png"))
            .string();
    write_png(path, tile_pictures(tiles, static_cast<int>(ids.size())));
    std::printf("wrote %s (%zu instances: train then test; colour row, part row)\n", path.c_str(),
                ids.size());
  }
  if (!any)
    throw InitError("render-catalog: unknown category '" + only +
                    "' (mug, pencil, sharpener, mug_tree)");
}

}  // namespace

void register_render_catalog_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("render-catalog",
                                 "Pictures of every catalog instance and its part labels");
  auto out = std::make_shared<std::string>();
  auto only = std::make_shared<std::string>();
  cmd->add_option("--out", *out, "output folder")->required();
  cmd->add_option("--category", *only, "only this category (mug, pencil, sharpener, mug_tree)");
  cmd->callback([out, only] { run(*out, *only); });
}

}  // namespace gendp::tools
